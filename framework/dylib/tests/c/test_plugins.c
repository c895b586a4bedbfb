/*
 * Test plugins for the loader's checks and error paths. One source, several libraries:
 *   (default)              materials `always_fails` and `aging_probe`
 *   -DTEST_NO_SYMBOL       exports no `strata_plugin`
 *   -DTEST_WRONG_ABI       declares ABI version 999
 *   -DTEST_BAD_SIZE        declares sizeof(StrataMaterial) 8 bytes short
 *   -DTEST_BAD_NAME        a material named "Bad Name"
 *   -DTEST_COLLISION       a material named `log_strain_elastic` (a built-in)
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "strata_plugin.h"

static const StrataProperty elastic_properties[3] = {
    {"bulk_modulus", "Pa", "bulk modulus K", 0.0, HUGE_VAL, 1, 0, 0.0},
    {"shear_modulus", "Pa", "shear modulus G", 0.0, HUGE_VAL, 1, 0, 0.0},
    {"density", "kg/m^3", "mass density", 0.0, HUGE_VAL, 1, 1, 2000.0},
};

/* Zero stress; the small-strain isotropic tangent K I(x)I + 2G (I - I(x)I/3), exact at f = I. */
static void zero_stress(const StrataMaterialInput *in, StrataMaterialOutput *out) {
    double k = in->properties[0], g = in->properties[1];
    memset(out->kirchhoff_stress, 0, sizeof out->kirchhoff_stress);
    memset(out->tangent, 0, sizeof out->tangent);
    for (int i = 0; i < 6; ++i) out->tangent[7 * i] = 2.0 * g;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out->tangent[6 * i + j] += k - 2.0 * g / 3.0;
}

/* `always_fails`: fine at f = I, a failure with a suggested step factor for any other f. */
static int32_t fails_update(const StrataMaterialInput *in, StrataMaterialOutput *out) {
    for (int k = 0; k < 9; ++k) {
        if (in->incremental_deformation_gradient[k] != ((k % 4 == 0) ? 1.0 : 0.0)) {
            snprintf(out->message, STRATA_MESSAGE_LEN, "always_fails refuses to deform (dt = %g s)", in->dt);
            out->step_factor = 0.25;
            return STRATA_FAILURE;
        }
    }
    zero_stress(in, out);
    return STRATA_OK;
}

static int32_t no_state(const double *p, double *state) {
    (void)p, (void)state;
    return STRATA_OK;
}

static int32_t moduli(const double *p, const double *state, double age, double phi, double *bulk, double *shear) {
    (void)state, (void)age;
    *bulk = phi * p[0];
    *shear = phi * p[1];
    return STRATA_OK;
}

static int32_t density(const double *p, double *rho) {
    *rho = p[2];
    return STRATA_OK;
}

/* `aging_probe`: zero stress; the state records what the host passed (F, time, aging values). */
enum { PROBE_F = 0, PROBE_TIME = 9, PROBE_PHI_N, PROBE_PHI, PROBE_TAU0, PROBE_HAS_TAU0, PROBE_VISCOPLASTIC, PROBE_N };

static const StrataProperty probe_properties[4] = {
    {"bulk_modulus", "Pa", "bulk modulus K", 0.0, HUGE_VAL, 1, 0, 0.0},
    {"shear_modulus", "Pa", "shear modulus G", 0.0, HUGE_VAL, 1, 0, 0.0},
    {"density", "kg/m^3", "mass density", 0.0, HUGE_VAL, 1, 1, 2000.0},
    {"reject", "1", "nonzero: check() rejects the parameters", 0.0, 1.0, 0, 1, 0.0},
};

static const StrataField probe_fields[2] = {{"deformation_gradient", 9}, {"probe", PROBE_N - 9}};

static int32_t probe_check(const double *p, char *message) {
    if (p[3] != 0.0) {
        snprintf(message, STRATA_MESSAGE_LEN, "reject = %g: told to reject", p[3]);
        return STRATA_INVALID;
    }
    return STRATA_OK;
}

static int32_t probe_init(const double *p, double *state) {
    (void)p;
    memset(state, 0, PROBE_N * sizeof(double));
    return STRATA_OK;
}

static int32_t probe_update(const StrataMaterialInput *in, StrataMaterialOutput *out) {
    if (in->n_state != PROBE_N || in->n_properties != 4) return STRATA_FAILURE;
    memcpy(out->state, in->deformation_gradient, 9 * sizeof(double));
    out->state[PROBE_TIME] = in->time;
    out->state[PROBE_PHI_N] = in->aging_n.modulus_factor;
    out->state[PROBE_PHI] = in->aging.modulus_factor;
    out->state[PROBE_TAU0] = in->aging.yield_stress;
    out->state[PROBE_HAS_TAU0] = in->aging.has_yield_stress;
    out->state[PROBE_VISCOPLASTIC] = in->viscoplasticity;
    zero_stress(in, out);
    return STRATA_OK;
}

static const StrataMaterial materials[2] = {
    {
#if defined(TEST_BAD_NAME)
        .name = "Bad Name",
#elif defined(TEST_COLLISION)
        .name = "log_strain_elastic",
#else
        .name = "always_fails",
#endif
        .description = "test: fails for every f other than I",
        .properties = elastic_properties,
        .fields = NULL,
        .n_properties = 3,
        .n_state = 0,
        .n_fields = 0,
        .flags = 0,
        .check = NULL,
        .init_state = no_state,
        .update = fails_update,
        .moduli = moduli,
        .density = density,
    },
    {
        .name = "aging_probe",
        .description = "test: records its inputs in the state",
        .properties = probe_properties,
        .fields = probe_fields,
        .n_properties = 4,
        .n_state = PROBE_N,
        .n_fields = 2,
        .flags = STRATA_MATERIAL_TAKES_AGING | STRATA_MATERIAL_FLOWS,
        .check = probe_check,
        .init_state = probe_init,
        .update = probe_update,
        .moduli = moduli,
        .density = density,
    },
};

static const StrataPlugin plugin = {
#if defined(TEST_WRONG_ABI)
    999u, sizeof(StrataPlugin), sizeof(StrataMaterial), sizeof(StrataAging), sizeof(StrataProperty),
    sizeof(StrataField), sizeof(StrataMaterialInput), sizeof(StrataMaterialOutput), sizeof(StrataAgingValues),
#elif defined(TEST_BAD_SIZE)
    STRATA_PLUGIN_ABI_VERSION, sizeof(StrataPlugin), sizeof(StrataMaterial) - 8, sizeof(StrataAging),
    sizeof(StrataProperty), sizeof(StrataField), sizeof(StrataMaterialInput), sizeof(StrataMaterialOutput),
    sizeof(StrataAgingValues),
#else
    STRATA_PLUGIN_HEADER,
#endif
    .n_materials = 2,
    .n_agings = 0,
    .name = "test-plugins",
    .materials = materials,
    .agings = NULL,
};

#if defined(TEST_NO_SYMBOL)
STRATA_EXPORT const StrataPlugin *not_the_entry_point(void) { return &plugin; }
#else
STRATA_EXPORT const StrataPlugin *strata_plugin(void) { return &plugin; }
#endif
