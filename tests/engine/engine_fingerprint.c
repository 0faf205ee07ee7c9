/* Prints a 64-bit FNV-1a fingerprint of every bit a run records: built
 * twice, once against the engine with its target_clones hot loop (the best
 * of AVX-512/AVX/SSE2 for this processor) and once against the same sources
 * compiled for plain x86-64 (HC_NO_TARGET_CLONES), so that the test
 * engine_clones_agree can compare the two. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hc_test_util.h"

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

int main(void)
{
    /* Soft walls, a soft segment, the generic exponent path too; then the
     * Blanes–Moan scheme and compensated precision on both paths. */
    uint64_t h = 1469598103934665603ull;
    const struct {
        double p;
        int integrator, precision;
    } runs[] = {
        {2.5, HC_INTEGRATOR_VERLET, HC_PRECISION_DOUBLE},
        {2.2, HC_INTEGRATOR_VERLET, HC_PRECISION_DOUBLE},
        {2.5, HC_INTEGRATOR_BLANES_MOAN4, HC_PRECISION_DOUBLE},
        {2.2, HC_INTEGRATOR_BLANES_MOAN4, HC_PRECISION_COMPENSATED},
        {2.5, HC_INTEGRATOR_VERLET, HC_PRECISION_COMPENSATED},
    };
    for (size_t k = 0; k < sizeof runs / sizeof runs[0]; k++) {
        hc_spec *s = hct_spec(38, "stainless_steel", 20000.0, 0, 1e-6);
        hct_walls_prefactor(s, 19.0);
        s->contact_exponent = runs[k].p;
        s->integrator = runs[k].integrator;
        s->precision = runs[k].precision;
        s->n_segments = 1;
        s->segments[0] = (hc_segment){19, 21, true, 3.0, true,
                                      *hc_material_find("rubber_hard")};
        s->record.ke_density_every_us = 50.0;
        hct_recorder rec;
        hct_recorder_init(&rec);
        hc_error err;
        if (hct_run(s, NULL, &rec, NULL, &err)) {
            fprintf(stderr, "run failed: %s\n", err.message);
            return 1;
        }
        for (size_t i = 0; i < rec.n_samples; i++) {
            const hc_sample *x = &rec.samples[i];
            double v[] = {x->kinetic_j, x->potential_j, x->vmax_mm_us,
                          x->force_left, x->force_right, x->impulse_left,
                          x->impulse_right};
            h = fnv(h, v, sizeof v);
        }
        for (size_t i = 0; i < rec.n_rows[HC_STREAM_KE_DENSITY]; i++) {
            const hct_vec_row *r = &rec.rows[HC_STREAM_KE_DENSITY][i];
            h = fnv(h, r->values, r->count * sizeof(double));
        }
        printf("%zu samples\n", rec.n_samples);
        hct_recorder_finish(&rec);
        free(s);
    }
    printf("fingerprint %016" PRIx64 "\n", h);
    return 0;
}
