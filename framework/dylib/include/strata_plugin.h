/*
 * strata_plugin.h: the C ABI of strata's run-time loadable material and aging plugins.
 *
 * A plugin is a shared library (`gcc -shared -fPIC`, or a Rust `cdylib`) that exports ONE symbol,
 *
 *     const StrataPlugin *strata_plugin(void);
 *
 * returning a pointer to static, immutable data: the ABI version, the sizes of the structs below as
 * the plugin was compiled, and tables of material laws and aging laws. The host (crate
 * `strata-dylib`) reads `abi_version` first, then checks every size, name and count before it
 * calls anything else, and keeps the library loaded for the rest of the process.
 *
 * Rules (both sides):
 * - Only plain data, pointers and lengths cross the boundary. Nothing is freed across it: every
 *   buffer belongs to the side that allocated it, and strings are static NUL-terminated UTF-8.
 * - Every function may be called concurrently from several threads (the host updates the stress
 *   points of a block in parallel): keep no mutable global state.
 * - Functions return a status (STRATA_OK, or any other value for a failure) and never abort, exit
 *   or longjmp. A Rust plugin must catch panics in every exported function (an escaping panic
 *   aborts the host).
 * - Tensors: 3x3 matrices are row-major, `a[3*i + j] = A_ij`. Symmetric tensors are Mandel
 *   6-vectors `[A11, A22, A33, sqrt2 A23, sqrt2 A13, sqrt2 A12]` and fourth-order tangents Mandel
 *   6x6 matrices, row-major `c[6*i + j]`, so that `(c : A)_i = sum_j c[6*i + j] A_j`.
 *
 * Changing any struct below changes STRATA_PLUGIN_ABI_VERSION.
 */
#ifndef STRATA_PLUGIN_H
#define STRATA_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Version of this header; the host refuses a plugin built against another one. */
#define STRATA_PLUGIN_ABI_VERSION 1u

/* Status codes. Any value other than STRATA_OK is a failure. */
#define STRATA_OK 0
/* A local failure of the stress update (e.g. no convergence of a return mapping): the host cuts
   the time step and retries from the committed state; after its last cut the run stops and the
   diagnosis quotes `message`. */
#define STRATA_FAILURE 1
/* `check`: the property values are not admissible (say why in `message`). */
#define STRATA_INVALID 2
/* A Rust plugin caught a panic. */
#define STRATA_PANIC 3

/* Length of the message buffers the host provides (including the terminating NUL). */
#define STRATA_MESSAGE_LEN 256

/* StrataMaterial.flags */
#define STRATA_MATERIAL_AGES 1u          /* the law's properties evolve with the age by themselves */
#define STRATA_MATERIAL_FLOWS 2u         /* the law is viscoplastic (effects.viscoplasticity) */
#define STRATA_MATERIAL_TAKES_AGING 4u   /* the law accepts an aging law ([materials.NAME.aging]) */

/* One property (scene parameter) of a law. The host validates the scene's value against the
   range and passes the values to every call, in the order of declaration. */
typedef struct StrataProperty {
    const char *name;        /* key in the scene's `parameters` table: [a-z][a-z0-9_]* */
    const char *unit;        /* SI unit, e.g. "Pa", "kg/m^3", "1" */
    const char *description; /* one line */
    double min;              /* lower bound (-HUGE_VAL: none) */
    double max;              /* upper bound, inclusive (HUGE_VAL: none) */
    uint32_t min_exclusive;  /* nonzero: the value must be > min (e.g. moduli) */
    uint32_t has_default;    /* nonzero: `default_value` applies when the scene omits the key */
    double default_value;
} StrataProperty;

/* One per-point output field (written to the VTU cell data): `components` consecutive values of
   the state, the fields taking the state in order. */
typedef struct StrataField {
    const char *name;
    uint32_t components;
} StrataField;

/* Values of an aging law at one age. Also what a material with STRATA_MATERIAL_TAKES_AGING gets
   from the scene's aging law (modulus_factor = 1 and no yield stress/viscosity without one). */
typedef struct StrataAgingValues {
    double modulus_factor;     /* phi(t) >= 1, phi(0) = 1, non-decreasing */
    double yield_stress;       /* tau0(t), Pa, if has_yield_stress */
    double viscosity;          /* eta(t), Pa s, if has_viscosity */
    uint32_t has_yield_stress;
    uint32_t has_viscosity;
} StrataAgingValues;

/* Inputs of one stress update, step n -> n+1. Read-only. The host only calls `update` with a
   finite `f` of det f > 0 (it fails the step itself otherwise). */
typedef struct StrataMaterialInput {
    double incremental_deformation_gradient[9]; /* f = F_{n+1} F_n^{-1} (plane strain: f_33 = 1) */
    double deformation_gradient[9];             /* F_{n+1}, total since the point's deposition */
    double time;   /* t_{n+1}, s. strata 0.1 passes the age (every point counts from its deposition) */
    double dt;     /* t_{n+1} - t_n, s (0 is possible) */
    double age_n;  /* age at t_n, s */
    double age;    /* age at t_{n+1}, s */
    StrataAgingValues aging_n; /* the scene's aging law at age_n (STRATA_MATERIAL_TAKES_AGING) */
    StrataAgingValues aging;   /* ... and at age */
    const double *properties;  /* n_properties values, in the order of declaration */
    const double *state;       /* committed state at t_n, n_state values */
    uint32_t n_properties;
    uint32_t n_state;
    uint32_t want_tangent;     /* nonzero: write `tangent` */
    uint32_t viscoplasticity;  /* nonzero: effects.viscoplasticity is on (flow allowed) */
} StrataMaterialInput;

/* Outputs of one stress update. */
typedef struct StrataMaterialOutput {
    double kirchhoff_stress[6]; /* tau_{n+1} = J sigma_{n+1}, Mandel */
    double tangent[36];         /* spatial tangent c, L_v tau = c : d, Mandel 6x6 (if want_tangent) */
    double *state;              /* host-owned, n_state values; holds a copy of the committed state
                                   on entry: write the new (trial) state */
    double step_factor;         /* 1 on entry. On failure, optionally a suggested factor in (0, 1)
                                   for the step size; the host reports it in the diagnosis */
    char message[STRATA_MESSAGE_LEN]; /* on failure: a NUL-terminated reason */
} StrataMaterialOutput;

/* A material law. All function pointers are required except `check`. */
typedef struct StrataMaterial {
    const char *name;        /* registry name used in scenes (`law = "..."`): [a-z][a-z0-9_]* */
    const char *description; /* what the law implements, with the equation reference */
    const StrataProperty *properties;
    const StrataField *fields; /* output fields, components adding up to at most n_state */
    uint32_t n_properties;
    uint32_t n_state;          /* doubles of state per stress point */
    uint32_t n_fields;
    uint32_t flags;            /* STRATA_MATERIAL_* */
    /* Checks the property values beyond their ranges (may be NULL). */
    int32_t (*check)(const double *properties, char *message /* STRATA_MESSAGE_LEN */);
    /* State of a freshly deposited, stress-free point. */
    int32_t (*init_state)(const double *properties, double *state);
    /* The stress update: a pure function of its inputs (Newton calls it repeatedly from the same
       committed state); at f = I, dt = 0 it returns the committed stress. */
    int32_t (*update)(const StrataMaterialInput *input, StrataMaterialOutput *output);
    /* Bulk and shear moduli (Pa) at `state` and `age`; `modulus_factor` is the scene's aging law
       at `age` (1 without one). Used by the pressure equation and its stabilisation. */
    int32_t (*moduli)(const double *properties, const double *state, double age, double modulus_factor,
                      double *bulk, double *shear);
    /* Mass density in the stress-free state, kg/m^3. */
    int32_t (*density)(const double *properties, double *density);
} StrataMaterial;

/* An aging law: properties as functions of the age. */
typedef struct StrataAging {
    const char *name;        /* registry name used in `[materials.NAME.aging] plugin = "..."` */
    const char *description;
    const StrataProperty *properties;
    uint32_t n_properties;
    /* Checks the property values beyond their ranges (may be NULL). */
    int32_t (*check)(const double *properties, char *message /* STRATA_MESSAGE_LEN */);
    /* The values at `age` (s). Required. */
    int32_t (*evaluate)(const double *properties, double age, StrataAgingValues *values);
} StrataAging;

/* What `strata_plugin()` returns. */
typedef struct StrataPlugin {
    uint32_t abi_version;   /* STRATA_PLUGIN_ABI_VERSION; first, so that any host can read it */
    uint32_t plugin_size;   /* sizeof(StrataPlugin) */
    uint32_t material_size; /* sizeof(StrataMaterial) */
    uint32_t aging_size;    /* sizeof(StrataAging) */
    uint32_t property_size; /* sizeof(StrataProperty) */
    uint32_t field_size;    /* sizeof(StrataField) */
    uint32_t input_size;    /* sizeof(StrataMaterialInput) */
    uint32_t output_size;   /* sizeof(StrataMaterialOutput) */
    uint32_t aging_values_size; /* sizeof(StrataAgingValues) */
    uint32_t n_materials;
    uint32_t n_agings;
    const char *name;       /* group name shown by `strata plugins` */
    const StrataMaterial *materials;
    const StrataAging *agings;
} StrataPlugin;

/* The first nine members of a StrataPlugin initialiser. */
#define STRATA_PLUGIN_HEADER                                                                        \
    STRATA_PLUGIN_ABI_VERSION, sizeof(StrataPlugin), sizeof(StrataMaterial), sizeof(StrataAging),  \
        sizeof(StrataProperty), sizeof(StrataField), sizeof(StrataMaterialInput),                  \
        sizeof(StrataMaterialOutput), sizeof(StrataAgingValues)

#if defined(_WIN32)
#define STRATA_EXPORT __declspec(dllexport)
#else
#define STRATA_EXPORT __attribute__((visibility("default")))
#endif

/* The one symbol a plugin exports. */
STRATA_EXPORT const StrataPlugin *strata_plugin(void);

#ifdef __cplusplus
}
#endif

#endif /* STRATA_PLUGIN_H */
