/* The material table against the paper's appendix: Eq. (2) must reproduce
 * every printed rho*D to its printed digits. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hertzchain/material.h"

/* The appendix's rho*D column exactly as printed, row for row. */
static const struct {
    const char *name;
    const char *printed;
} paper[] = {
    {"diamond", "0.00415"},      {"quartz", "0.00445"},
    {"boron_carbide", "0.00805"}, {"magnesium_oxide", "0.0209"},
    {"pyrex", "0.0479"},         {"stainless_steel", "0.0551"},
    {"red_oak_wood", "0.0786"},  {"plutonium", "0.293"},
    {"polyurethane_ii", "0.367"}, {"pvc", "0.450"},
    {"polyurethane_iii", "0.698"}, {"polyurethane_i", "1.01"},
    {"teflon", "1.76"},          {"parylene_teflon", "4.644"},
    {"cork", "7.91"},            {"polyolefin_elastomer", "26.5"},
    {"rubber_hard", "46.2"},     {"silicone_rubber", "52.4"},
};

/* Digits after the decimal point of a printed number. */
static int decimals(const char *s)
{
    const char *dot = strchr(s, '.');
    return dot ? (int)strlen(dot + 1) : 0;
}

static void rho_d_of_every_material_matches_the_paper_table(void **state)
{
    (void)state;
    size_t count;
    const hc_material *t = hc_material_table(&count);
    assert_int_equal(count, 18);
    for (size_t i = 0; i < count; i++) {
        assert_string_equal(t[i].name, paper[i].name);
        double rho_d = t[i].density_mg_mm3 * hc_contact_d(&t[i], &t[i]);
        char got[32];
        snprintf(got, sizeof got, "%.*f", decimals(paper[i].printed), rho_d);
        if (strcmp(got, paper[i].printed) != 0)
            fail_msg("%s: rho*D = %.6g prints as %s, the paper prints %s",
                     t[i].name, rho_d, got, paper[i].printed);
    }
}

static void steel_grain_prefactor_is_the_papers_0_0071(void **state)
{
    (void)state;
    const hc_material *s = hc_material_find("stainless_steel");
    assert_non_null(s);
    /* "a grain-grain force prefactor of D_g = 0.0071 (mm us^2/mg)": Eq. (2)
     * gives 0.0070490, which the paper rounds (0.00705 -> 0.0071); its
     * rho*D = 0.0551 fixes the third digit. */
    double d = hc_contact_d(s, s);
    assert_true(fabs(d - 0.0071) < 1e-4);
    assert_true(fabs(d - 0.0070490) < 1e-7);
}

static void homogeneous_wall_potential_is_sqrt2_larger(void **state)
{
    (void)state;
    /* Methods: with R_wall -> infinity the end-grain/wall potential is a
     * factor sqrt(2) larger than the grain-grain one for equal grains. */
    double d = 0.0071, r = 6.0;
    assert_true(fabs(hc_contact_a_wall(d, r) / hc_contact_a_grains(d, r, r) -
                     sqrt(2.0)) < 1e-14);
}

static void unknown_material_is_not_found(void **state)
{
    (void)state;
    assert_null(hc_material_find("unobtainium"));
    assert_null(hc_material_find(NULL));
    assert_true(hc_material_paper_rho_d("unobtainium") == 0);
}

static void steel_sphere_of_6_mm_weighs_7075_mg(void **state)
{
    (void)state;
    /* 4/3 pi 6^3 * 7.82 = 7075.37 mg */
    assert_true(fabs(hc_sphere_mass_mg(6.0, 7.82) - 7075.3691) < 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rho_d_of_every_material_matches_the_paper_table),
        cmocka_unit_test(steel_grain_prefactor_is_the_papers_0_0071),
        cmocka_unit_test(homogeneous_wall_potential_is_sqrt2_larger),
        cmocka_unit_test(unknown_material_is_not_found),
        cmocka_unit_test(steel_sphere_of_6_mm_weighs_7075_mg),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
