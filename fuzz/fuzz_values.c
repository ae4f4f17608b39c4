/* Fuzz target: summary.json and analysis.json as grains reproduce reads them
 * (rp_load_results, then the numbers the figures and the report take from
 * them: rp_json_number paths, rp_run_q, the q-law fit). The input is split at
 * "\n%%\n": part 1 is summary.json, part 2 analysis.json. */
#include "fuzz_common.h"

#include "../src/reproduce/reproduce_internal.h"

static const char *const paths[] = {
    "q", "heatings", "collisions", "alpha", "alpha_err", "sigma_x", "kurtosis_x", "two.alpha_1", "rings.2.alpha_1",
    "rings.0.verdict", "n6r.mean", "profiles.nbins", "three.v_c2", "parameters.eta", "0", "rings.-1", "rings.99999999999",
    "a.b.c.d.e.f.g.h", "", ".", "..", NULL};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_part parts[2];
    size_t nparts = fuzz_split(data, size, parts, 2);
    fuzz_write_file(dir, "summary.json", parts[0].data, parts[0].size);
    if (nparts > 1) fuzz_write_file(dir, "analysis.json", parts[1].data, parts[1].size);

    static rp_run runs[3]; /* large (paths and parameters): not on the stack */
    memset(runs, 0, sizeof runs);
    static const char *const drives[] = {"wall", "uniform", "none"};
    for (int k = 0; k < 3; ++k) {
        rp_run *r = &runs[k];
        snprintf(r->command, sizeof r->command, "%s", k == 2 ? "model" : "run");
        snprintf(r->dir, sizeof r->dir, "%s", dir);
        snprintf(r->params[0].name, sizeof r->params[0].name, "drive");
        snprintf(r->params[0].value, sizeof r->params[0].value, "%s", drives[k]);
        snprintf(r->params[1].name, sizeof r->params[1].name, "n");
        snprintf(r->params[1].value, sizeof r->params[1].value, "%d", 100 * (k + 1));
        r->nparams = 2;
        r->state = RP_DONE;
        rp_load_results(NULL, r);
        double e;
        (void)rp_run_q(r, &e);
        for (int p = 0; paths[p]; ++p) {
            (void)rp_json_number(r->summary, paths[p]);
            (void)rp_json_number(r->analysis, paths[p]);
        }
    }
    rp_context ctx = {.runs = runs, .nruns = 3};
    int idx[3] = {0, 1, 2};
    double b, b_err, a;
    rp_fit_q_law(&ctx, idx, 3, &b, &b_err, &a);
    for (int k = 0; k < 3; ++k) {
        cJSON_Delete(runs[k].summary);
        cJSON_Delete(runs[k].analysis);
    }
    return 0;
}
