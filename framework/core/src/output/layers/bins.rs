//! Fixed-width bins along one coordinate, accumulating a weighted mean per bin.

/// Bins `[origin + i·width, origin + (i + 1)·width)` over the whole real line (created as
/// samples arrive), each with `Σ w·v`, `Σ w` and the number of samples.
#[derive(Debug, Clone)]
pub struct Bins {
    width: f64,
    /// Lowest bin index present (`None`: no sample yet).
    first: Option<i64>,
    /// `(Σ w·v, Σ w, samples)` of bins `first, first + 1, …`.
    sums: Vec<(f64, f64, usize)>,
}

/// One bin's accumulated values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin {
    /// Centre of the bin, in the binned coordinate's unit.
    pub centre: f64,
    /// Weighted mean `Σ w·v / Σ w` (NaN for an empty bin).
    pub mean: f64,
    /// `Σ w`.
    pub weight: f64,
    /// Number of samples.
    pub samples: usize,
}

impl Bins {
    /// Empty bins of `width` (positive) with a bin edge at 0.
    pub fn new(width: f64) -> Self {
        Self { width, first: None, sums: Vec::new() }
    }

    /// Width of a bin.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Index of the bin that holds `x`.
    pub fn index(&self, x: f64) -> i64 {
        (x / self.width).floor() as i64
    }

    /// Adds the sample `v` of weight `w` at `x`.
    pub fn add(&mut self, x: f64, v: f64, w: f64) {
        let i = self.index(x);
        let first = *self.first.get_or_insert(i);
        if i < first {
            let mut grown = vec![(0.0, 0.0, 0); (first - i) as usize];
            grown.append(&mut self.sums);
            self.sums = grown;
            self.first = Some(i);
        }
        let k = (i - self.first.unwrap_or(i)) as usize;
        if k >= self.sums.len() {
            self.sums.resize(k + 1, (0.0, 0.0, 0));
        }
        let s = &mut self.sums[k];
        s.0 += w * v;
        s.1 += w;
        s.2 += 1;
    }

    /// The bins from the lowest to the highest with a sample (empty ones between included).
    pub fn bins(&self) -> Vec<Bin> {
        let Some(first) = self.first else { return Vec::new() };
        self.sums
            .iter()
            .enumerate()
            .map(|(k, &(wv, w, samples))| Bin {
                centre: ((first + k as i64) as f64 + 0.5) * self.width,
                mean: if w > 0.0 { wv / w } else { f64::NAN },
                weight: w,
                samples,
            })
            .collect()
    }
}

/// The largest value per bin of the samples `(x, v)`: `(bin index, max v)` over the bins that hold
/// a sample, in increasing bin order.
pub fn bin_maxima(width: f64, samples: impl Iterator<Item = (f64, f64)>) -> std::collections::BTreeMap<i64, f64> {
    let mut out = std::collections::BTreeMap::new();
    for (x, v) in samples {
        let e = out.entry((x / width).floor() as i64).or_insert(f64::NEG_INFINITY);
        if v > *e {
            *e = v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_means_per_bin_grow_both_ways() {
        let mut b = Bins::new(0.5);
        b.add(0.1, 2.0, 1.0);
        b.add(0.2, 4.0, 3.0);
        b.add(-0.7, 1.0, 1.0);
        let bins = b.bins();
        assert_eq!(bins.len(), 3);
        assert_eq!(bins[0].centre, -0.75);
        assert!(bins[1].mean.is_nan() && bins[1].samples == 0);
        assert_eq!((bins[2].centre, bins[2].mean, bins[2].weight, bins[2].samples), (0.25, 3.5, 4.0, 2));
    }

    #[test]
    fn maxima_per_bin() {
        let m = bin_maxima(1.0, [(0.5, 1.0), (0.7, 3.0), (-0.2, 2.0)].into_iter());
        assert_eq!(m.into_iter().collect::<Vec<_>>(), vec![(-1, 2.0), (0, 3.0)]);
    }
}
