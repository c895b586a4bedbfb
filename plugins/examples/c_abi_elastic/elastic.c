/*
 * Example run-time plugin in C for strata (ABI of framework/dylib/include/strata_plugin.h):
 *
 * - material `c_log_strain_elastic`: log-strain (Hencky) hyperelasticity with constant moduli
 *   (docs/theory.md, numerics section 2 with phi = 1), state b_e (row-major 3x3), exact spatial
 *   tangent (numerics section 6). The eigen-decomposition of b_e is a cyclic Jacobi iteration,
 *   which stays accurate for repeated eigenvalues (a closed-form Cardano solver does not);
 * - aging law `c_exponential_aging`: phi(t) = 1 + a (1 - exp(-t/T)),
 *   tau0(t) = tau_D + dtau (1 - exp(-t/T)), constant viscosity eta.
 *
 * Build: gcc -O2 -shared -fPIC -I framework/dylib/include \
 *            plugins/examples/c_abi_elastic/elastic.c -o libc_abi_elastic.so -lm
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "strata_plugin.h"

/* ---- symmetric 3x3 eigen-decomposition: cyclic Jacobi -------------------------------------- */

/* Eigenvalues w and eigenvectors (columns of v) of the symmetric matrix a. Each rotation zeroes
   one off-diagonal entry; sweeps repeat until every off-diagonal entry is negligible against the
   diagonal (quadratic convergence: 4-6 sweeps), so the result is accurate to round-off also for
   equal and nearly equal eigenvalues. */
static void jacobi3(double a_in[3][3], double w[3], double v[3][3]) {
    double a[3][3];
    memcpy(a, a_in, sizeof a);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) v[i][j] = (i == j) ? 1.0 : 0.0;
    for (int sweep = 0; sweep < 50; ++sweep) {
        int rotated = 0;
        for (int p = 0; p < 2; ++p) {
            for (int q = p + 1; q < 3; ++q) {
                double apq = a[p][q];
                if (fabs(apq) <= 1e-300 || fabs(apq) <= 1e-18 * (fabs(a[p][p]) + fabs(a[q][q]))) {
                    a[p][q] = a[q][p] = 0.0;
                    continue;
                }
                rotated = 1;
                double theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                double t = fabs(theta) > 1e150 ? 0.5 / theta
                                               : copysign(1.0, theta) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                a[p][p] -= t * apq;
                a[q][q] += t * apq;
                a[p][q] = a[q][p] = 0.0;
                int r = 3 - p - q; /* the third index */
                double arp = a[r][p], arq = a[r][q];
                a[r][p] = a[p][r] = c * arp - s * arq;
                a[r][q] = a[q][r] = s * arp + c * arq;
                for (int k = 0; k < 3; ++k) {
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
        if (!rotated) break;
    }
    for (int i = 0; i < 3; ++i) w[i] = a[i][i];
}

/* ---- Mandel helpers (strata::tensor convention) --------------------------------------------- */

static const double SQRT2 = 1.41421356237309504880;

/* Mandel vector of sym(x y^T). */
static void sym_dyad(const double x[3], const double y[3], double m[6]) {
    m[0] = x[0] * y[0];
    m[1] = x[1] * y[1];
    m[2] = x[2] * y[2];
    m[3] = SQRT2 * 0.5 * (x[1] * y[2] + x[2] * y[1]);
    m[4] = SQRT2 * 0.5 * (x[0] * y[2] + x[2] * y[0]);
    m[5] = SQRT2 * 0.5 * (x[0] * y[1] + x[1] * y[0]);
}

/* Delta coth Delta, with its series near 0 (limit 1), so the shear terms of the tangent are exact
   at every eigenvalue gap. */
static double delta_coth_delta(double d) {
    if (fabs(d) < 1e-4) {
        double d2 = d * d;
        return 1.0 + d2 / 3.0 - d2 * d2 / 45.0;
    }
    return d / tanh(d);
}

/* ---- material: c_log_strain_elastic ---------------------------------------------------------- */

enum { BULK, SHEAR, DENSITY, N_ELASTIC_PROPERTIES };

static const StrataProperty elastic_properties[N_ELASTIC_PROPERTIES] = {
    {"bulk_modulus", "Pa", "bulk modulus K", 0.0, HUGE_VAL, 1, 0, 0.0},
    {"shear_modulus", "Pa", "shear modulus G", 0.0, HUGE_VAL, 1, 0, 0.0},
    {"density", "kg/m^3", "mass density in the stress-free state", 0.0, HUGE_VAL, 1, 0, 0.0},
};

static const StrataField elastic_fields[1] = {{"elastic_left_cauchy_green", 9}};

static int32_t elastic_init_state(const double *properties, double *state) {
    (void)properties;
    for (int k = 0; k < 9; ++k) state[k] = (k % 4 == 0) ? 1.0 : 0.0;
    return STRATA_OK;
}

static int32_t elastic_update(const StrataMaterialInput *in, StrataMaterialOutput *out) {
    const double *f = in->incremental_deformation_gradient; /* row-major */
    const double *b_n = in->state;                          /* committed b_e, row-major */
    const double k_mod = in->properties[BULK], g_mod = in->properties[SHEAR];

    /* Trial b_e = f b_n f^T. */
    double fb[3][3], b[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            fb[i][j] = 0.0;
            for (int k = 0; k < 3; ++k) fb[i][j] += f[3 * i + k] * b_n[3 * k + j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            b[i][j] = 0.0;
            for (int k = 0; k < 3; ++k) b[i][j] += fb[i][k] * f[3 * j + k];
        }
    double lambda2[3], n[3][3];
    jacobi3(b, lambda2, n);
    if (!(lambda2[0] > 0.0 && lambda2[1] > 0.0 && lambda2[2] > 0.0)) {
        snprintf(out->message, STRATA_MESSAGE_LEN, "trial b_e is not positive definite (eigenvalues %g %g %g)",
                 lambda2[0], lambda2[1], lambda2[2]);
        return STRATA_FAILURE;
    }

    /* Principal log strains and Kirchhoff stresses. */
    double eps[3], tau[3], vol = 0.0;
    for (int a = 0; a < 3; ++a) {
        eps[a] = 0.5 * log(lambda2[a]);
        vol += eps[a];
    }
    for (int a = 0; a < 3; ++a) tau[a] = k_mod * vol + 2.0 * g_mod * (eps[a] - vol / 3.0);

    /* tau = sum tau_A n_A n_A^T (Mandel), and the new state b_e = the trial one. */
    double m[3][6], na[3][3];
    for (int a = 0; a < 3; ++a) {
        for (int i = 0; i < 3; ++i) na[a][i] = n[i][a];
        sym_dyad(na[a], na[a], m[a]);
    }
    for (int r = 0; r < 6; ++r) out->kirchhoff_stress[r] = tau[0] * m[0][r] + tau[1] * m[1][r] + tau[2] * m[2][r];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out->state[3 * i + j] = b[i][j];

    if (in->want_tangent) {
        /* c = sum_AB (a_AB - 2 tau_A delta_AB) m_A m_B^T + 2 sum_{A != B} c_AB m_AB m_AB^T,
           a_AB = K + 2G (delta_AB - 1/3), c_AB = G Delta coth Delta - (tau_A + tau_B)/2,
           Delta = eps_B - eps_A. */
        double *c = out->tangent;
        memset(c, 0, 36 * sizeof(double));
        for (int a = 0; a < 3; ++a)
            for (int bb = 0; bb < 3; ++bb) {
                double a_ab = k_mod + 2.0 * g_mod * ((a == bb ? 1.0 : 0.0) - 1.0 / 3.0) - (a == bb ? 2.0 * tau[a] : 0.0);
                for (int r = 0; r < 6; ++r)
                    for (int s = 0; s < 6; ++s) c[6 * r + s] += a_ab * m[a][r] * m[bb][s];
            }
        for (int a = 0; a < 3; ++a)
            for (int bb = 0; bb < 3; ++bb) {
                if (a == bb) continue;
                double c_ab = g_mod * delta_coth_delta(eps[bb] - eps[a]) - 0.5 * (tau[a] + tau[bb]);
                double mab[6];
                sym_dyad(na[a], na[bb], mab);
                for (int r = 0; r < 6; ++r)
                    for (int s = 0; s < 6; ++s) c[6 * r + s] += 2.0 * c_ab * mab[r] * mab[s];
            }
    }
    return STRATA_OK;
}

static int32_t elastic_moduli(const double *properties, const double *state, double age, double modulus_factor,
                              double *bulk, double *shear) {
    (void)state, (void)age, (void)modulus_factor;
    *bulk = properties[BULK];
    *shear = properties[SHEAR];
    return STRATA_OK;
}

static int32_t elastic_density(const double *properties, double *density) {
    *density = properties[DENSITY];
    return STRATA_OK;
}

/* ---- aging law: c_exponential_aging ---------------------------------------------------------- */

enum { GAIN, TIME_CONSTANT, TAU_D, TAU_GAIN, VISCOSITY, N_AGING_PROPERTIES };

static const StrataProperty aging_properties[N_AGING_PROPERTIES] = {
    {"modulus_gain", "1", "a: the modulus factor tends to 1 + a", 0.0, HUGE_VAL, 0, 1, 4.0},
    {"time_constant", "s", "T of the exponential build-up", 0.0, HUGE_VAL, 1, 1, 600.0},
    {"initial_yield_stress", "Pa", "tau_D, yield stress at deposition", 0.0, HUGE_VAL, 0, 1, 600.0},
    {"yield_stress_gain", "Pa", "dtau: the yield stress tends to tau_D + dtau", 0.0, HUGE_VAL, 0, 1, 2400.0},
    {"viscosity", "Pa s", "plastic viscosity eta (constant)", 0.0, HUGE_VAL, 0, 1, 50.0},
};

static int32_t aging_evaluate(const double *p, double age, StrataAgingValues *values) {
    double t = age > 0.0 ? age : 0.0;
    double growth = -expm1(-t / p[TIME_CONSTANT]); /* 1 - exp(-t/T), accurate for small t */
    values->modulus_factor = 1.0 + p[GAIN] * growth;
    values->yield_stress = p[TAU_D] + p[TAU_GAIN] * growth;
    values->viscosity = p[VISCOSITY];
    values->has_yield_stress = 1;
    values->has_viscosity = 1;
    return STRATA_OK;
}

/* ---- the plugin table ------------------------------------------------------------------------ */

static const StrataMaterial materials[1] = {{
    .name = "c_log_strain_elastic",
    .description = "Log-strain (Hencky) hyperelasticity with constant moduli, in C (Jacobi eigen-solver)",
    .properties = elastic_properties,
    .fields = elastic_fields,
    .n_properties = N_ELASTIC_PROPERTIES,
    .n_state = 9,
    .n_fields = 1,
    .flags = 0,
    .check = NULL,
    .init_state = elastic_init_state,
    .update = elastic_update,
    .moduli = elastic_moduli,
    .density = elastic_density,
}};

static const StrataAging agings[1] = {{
    .name = "c_exponential_aging",
    .description = "Exponential build-up: phi = 1 + a (1 - exp(-t/T)), tau0 = tau_D + dtau (1 - exp(-t/T)), "
                   "constant eta. Defaults are placeholders",
    .properties = aging_properties,
    .n_properties = N_AGING_PROPERTIES,
    .check = NULL,
    .evaluate = aging_evaluate,
}};

static const StrataPlugin plugin = {
    STRATA_PLUGIN_HEADER,
    .n_materials = 1,
    .n_agings = 1,
    .name = "c-abi-elastic",
    .materials = materials,
    .agings = agings,
};

STRATA_EXPORT const StrataPlugin *strata_plugin(void) { return &plugin; }
