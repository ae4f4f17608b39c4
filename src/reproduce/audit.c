/* What keeps the report's explanations honest (docs/reproduce.md, "One reading of the
 * paper"): the one wall reading every wall figure uses, the check that no explanation
 * rests on another reading, the estimators declared before any comparison, and the
 * generated sensitivity table (every statement's value under every reading). */
#include <stdlib.h>
#include <string.h>

#include "grains/run.h"
#include "reproduce_internal.h"

static void html(FILE *f, const char *s)
{
    for (; *s; ++s) {
        if (*s == '<') fputs("&lt;", f);
        else if (*s == '>') fputs("&gt;", f);
        else if (*s == '&') fputs("&amp;", f);
        else fputc(*s, f);
    }
}

int rp_wall_reading(const rp_context *ctx, char *out, size_t len)
{
    enum { MAXR = 8 };
    const char *seen[MAXR];
    int ns = 0;
    for (int i = 0; i < ctx->nruns; ++i) {
        const rp_run *r = &ctx->runs[i];
        const char *drive = rp_param_get(r->params, r->nparams, "drive");
        const char *wall = rp_param_get(r->params, r->nparams, "wall");
        if (!((drive && !strcmp(drive, "wall")) || (wall && !strcmp(wall, "heated")))) continue;
        const char *kick = rp_param_get(r->params, r->nparams, "wall_kick");
        if (!kick) kick = "normal"; /* the run's default */
        int k = 0;
        while (k < ns && strcmp(seen[k], kick)) ++k;
        if (k == ns && ns < MAXR) seen[ns++] = kick;
    }
    size_t used = 0;
    out[0] = '\0';
    for (int k = 0; k < ns && used + 1 < len; ++k)
        used += (size_t)snprintf(out + used, len - used, "%s%s", k ? ", " : "", seen[k]);
    return ns;
}

static int word_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
}

/* name occurs in text as a whole word; a plain word (no '-': "normal") only after
 * "wall_kick = " or "wall_kick=", since it is also English */
static int mentions(const char *text, const char *name)
{
    size_t n = strlen(name);
    int plain = !strchr(name, '-');
    for (const char *p = strstr(text, name); p; p = strstr(p + 1, name)) {
        if ((p > text && word_char(p[-1])) || word_char(p[n])) continue;
        if (!plain) return 1;
        size_t before = (size_t)(p - text);
        if ((before >= 12 && !strncmp(p - 12, "wall_kick = ", 12)) || (before >= 10 && !strncmp(p - 10, "wall_kick=", 10)))
            return 1;
    }
    return 0;
}

const char *rp_names_other_reading(const char *text, const char *reading)
{
    for (int k = 0; grains_wall_kick_names[k]; ++k)
        if (strcmp(grains_wall_kick_names[k], reading) && mentions(text, grains_wall_kick_names[k]))
            return grains_wall_kick_names[k];
    return NULL;
}

void rp_reading_header(const rp_context *ctx, FILE *f)
{
    char reading[256];
    int n = rp_wall_reading(ctx, reading, sizeof reading);
    if (!n) return;
    fprintf(f, "<p class=banner id=one-reading><b>One reading of the paper for every wall figure: "
               "<code>wall_kick = ");
    html(f, reading);
    fprintf(f, "</code>.</b> ");
    if (n > 1)
        fprintf(f, "<span class=bad>The wall-heated runs of this report use %d different readings: the rule below "
                   "does not hold for it.</span> ", n);
    fprintf(f, "The paper's wall kick (\"Heating occurs by adding a random amount of velocity to v<sub>⊥</sub>. Then "
               "after collision with the boundary one has: v' = v - 2 v<sub>⊥</sub> + √h f(t)\") admits several "
               "readings. The one used was chosen before any velocity distribution was compared, by the only "
               "quantity the paper states for the drive itself, q (0.08, 1.3 and 0.13 at its three quoted points): "
               "of the readings with a steady state, the one whose q is within 12%% of all three (section "
               "<a href=\"#readings\">q under every reading</a>). Other readings appear only in the generated "
               "<a href=\"#sensitivity\">sensitivity table</a>, never as a row's explanation: a row whose "
               "explanation names another reading is counted unexplained. Each kind of statement has one "
               "estimator, declared in advance (<a href=\"#estimators\">estimators</a>).</p>\n");
}

/* One estimator per kind of statement, fixed from the statement's text before any
 * comparison and the same for every row of that kind (docs/reproduce.md, "Estimators"). */
static const char *const estimators[][2] = {
    {"α, one exponent \"over the whole range\"",
     "slope of the one-regime fit of -ln(-ln P) against ln(v<sub>x</sub>/σ<sub>x</sub>) over the whole measured range "
     "(bins with ≥ 10 counts, sparse tail bins merged); analysis.json <code>alpha</code>"},
    {"α<sub>1</sub>, α<sub>2</sub>, v<sub>c</sub> (\"crosses over to α<sub>2</sub> above v<sub>c</sub>\")",
     "the two-regime (one kink) fit over the same whole range; <code>alpha_1</code>, <code>alpha_2</code>, "
     "<code>v_c</code> (per ring: <code>rings.k.*</code>)"},
    {"α<sub>3</sub>, \"two crossovers\"",
     "the three-regime (two kinks) fit over the same whole range; <code>rings.k.alpha_3</code>, "
     "<code>second_crossover</code> (true when the third segment is needed)"},
    {"\"one exponent\" / \"two regimes\"",
     "the majority of the replicas' per-run verdicts, with α<sub>1</sub> - α<sub>2</sub> of the two-regime fit over "
     "the replicas (One exponent or two)"},
    {"q", "summary.json <code>q</code> = heatings / (2 collisions), every kick a heating; mean over replicas"},
    {"q ~ (Nφ)<sup>b</sup>", "least-squares b of ln q against ln(Nφ) over every point of the figure (each point's mean q)"},
    {"mean N<sub>6r</sub>", "analysis.json <code>n6r.mean</code> in the gas the statement describes (a homogeneous one: "
                            "periodic box, uniform heating)"},
    {"clustering transition", "the η interval where the replica majority of <code>cluster.clustered</code> switches"},
    {"density within a ring", "<code>ring_density_variation_max</code>: (max - min)/mean over 4 sub-rings"},
    {"trend", "the field's replica means in order of the parameter: every step and first to last beyond 2σ"},
};

void rp_estimators_section(FILE *f)
{
    fprintf(f, "<h2 id=estimators>Estimators, declared in advance</h2>\n<p>One estimator per kind of statement, "
               "fixed from the statement's text before any comparison and never changed for one row. Where one "
               "misses a feature the paper describes (the three-regime fit on the outer rings' rise), the row says "
               "that the cause is our method (class <code>defect</code>), not a reading.</p>\n"
               "<table><tr><th>statement</th><th>estimator</th></tr>\n");
    for (size_t k = 0; k < sizeof estimators / sizeof *estimators; ++k)
        fprintf(f, "<tr><td>%s</td><td>%s</td></tr>\n", estimators[k][0], estimators[k][1]);
    fprintf(f, "</table>\n");
}

/* field col (0-based) of a tab-separated line into out */
static void field(const char *line, int col, char *out, size_t len)
{
    out[0] = '\0';
    for (int c = 0; line && c < col; ++c) {
        line = strchr(line, '\t');
        if (line) ++line;
    }
    if (!line) return;
    size_t n = strcspn(line, "\t");
    snprintf(out, len, "%.*s", (int)n, line);
}

/* docs/data/sensitivity_<which>.tsv (scripts/sensitivity.sh quick|full): rows reading, id,
 * ours, class; shown as statements x readings, the presets' reading first; its first
 * comment line (which readings were run, from which build) is shown above it. */
static void sensitivity_table(const rp_context *ctx, FILE *f, const char *which, const char *reading)
{
    char path[RP_PATH + 96];
    snprintf(path, sizeof path, "%s/../docs/data/sensitivity_%s.tsv", ctx->opt->presets_dir, which);
    char *text = rp_read_text(path);
    if (!text) {
        fprintf(f, "<p class=na>%s: <code>", which);
        html(f, path);
        fprintf(f, "</code> not found (<code>scripts/sensitivity.sh %s</code> writes it).</p>\n", which);
        return;
    }
    enum { MAXL = 1024, MAXR = 8, MAXI = RP_MAX_STATEMENTS };
    char **lines = calloc(MAXL, sizeof *lines);
    char (*ids)[64] = calloc(MAXI, sizeof *ids);
    char readings[MAXR][32];
    if (!lines || !ids) {
        fprintf(f, "<p class=na>%s: out of memory</p>\n", which);
        free(lines);
        free(ids);
        free(text);
        return;
    }
    int nl = 0, nr = 0, ni = 0;
    for (char *save = NULL, *l = strtok_r(text, "\n", &save); l && nl < MAXL; l = strtok_r(NULL, "\n", &save))
        if (l[0] != '#') lines[nl++] = l;
    if (reading[0]) snprintf(readings[nr++], sizeof readings[0], "%s", reading);
    for (int i = 0; i < nl; ++i) {
        char r[32], id[64];
        field(lines[i], 0, r, sizeof r);
        field(lines[i], 1, id, sizeof id);
        int k = 0;
        while (k < nr && strcmp(readings[k], r)) ++k;
        if (k == nr && nr < MAXR) snprintf(readings[nr++], sizeof readings[0], "%s", r);
        k = 0;
        while (k < ni && strcmp(ids[k], id)) ++k;
        if (k == ni && ni < MAXI) snprintf(ids[ni++], sizeof ids[0], "%s", id);
    }
    fprintf(f, "<h3>%s run</h3>\n<p><small>from <code>", which);
    html(f, path);
    fprintf(f, "</code>");
    if (text[0] == '#') {
        fprintf(f, ": ");
        size_t n = strcspn(text + 1, "\n");
        char head[512];
        snprintf(head, sizeof head, "%.*s", (int)(n < sizeof head ? n : sizeof head - 1), text + 1);
        html(f, head);
    }
    fprintf(f, "</small></p>\n<table><tr><th>statement</th>");
    int count[MAXR] = {0};
    for (int k = 0; k < nr; ++k) {
        fprintf(f, "<th>");
        html(f, readings[k]);
        fprintf(f, "%s</th>", !strcmp(readings[k], reading) ? " (the presets')" : "");
    }
    fprintf(f, "</tr>\n");
    for (int s = 0; s < ni; ++s) {
        fprintf(f, "<tr><td><a href=\"#%s\">%s</a></td>", ids[s], ids[s]);
        for (int k = 0; k < nr; ++k) {
            int found = 0;
            for (int i = 0; i < nl && !found; ++i) {
                char r[32], id[64], ours[256], cls[64];
                field(lines[i], 0, r, sizeof r);
                field(lines[i], 1, id, sizeof id);
                if (strcmp(r, readings[k]) || strcmp(id, ids[s])) continue;
                found = 1;
                field(lines[i], 2, ours, sizeof ours);
                field(lines[i], 3, cls, sizeof cls);
                int ok = !strcmp(cls, "agrees");
                count[k] += ok;
                fprintf(f, "<td class=%s>", ok ? "ok" : !strcmp(cls, "not evaluated") ? "na" : "bad");
                html(f, ours);
                fprintf(f, "<br><small>%s</small></td>", ok ? "agrees" : cls);
            }
            if (!found) fprintf(f, "<td>—</td>");
        }
        fprintf(f, "</tr>\n");
    }
    fprintf(f, "<tr><th>agree</th>");
    for (int k = 0; k < nr; ++k) fprintf(f, "<th>%d of %d</th>", count[k], ni);
    fprintf(f, "</tr></table>\n");
    free(lines);
    free(ids);
    free(text);
}

void rp_sensitivity_section(const rp_context *ctx, FILE *f)
{
    char reading[256];
    if (rp_wall_reading(ctx, reading, sizeof reading) != 1) reading[0] = '\0';
    fprintf(f, "<h2 id=sensitivity>Sensitivity: every statement under every wall reading</h2>\n<p>Generated by "
               "<code>scripts/sensitivity.sh</code>: the same presets with only <code>wall_kick</code> changed, our "
               "value and verdict class (with this table's causes, so \"differs, explained\" means the cause "
               "column holds for that reading too, which is not checked). Information only: no row of the table "
               "above is explained by a column here. Statements of figures without wall heating do not depend on "
               "the reading and are not repeated. The vector readings have no steady state (their tangential kicks "
               "random-walk the angular momentum): their values depend on the run length.</p>\n");
    sensitivity_table(ctx, f, "quick", reading);
    sensitivity_table(ctx, f, "full", reading);
}
