/* Presets: presets/<figure>/figure.conf (what to plot) and presets/<figure>/<group>.spec
 * (the runs, one group per file, in the sweep's SPEC syntax plus quick.name lines).
 * A value "@group{k=v}:field" is a number read from summary.json of a finished run
 * of another group of the same figure (the model at the simulation's measured q). */
#include <ctype.h>
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/keyvalue.h"
#include "grains/sweep.h"
#include "grains/observers.h"
#include "reproduce_internal.h"

const char *rp_param_get(const rp_param *params, int n, const char *name)
{
    for (int i = 0; i < n; ++i)
        if (!strcmp(params[i].name, name)) return params[i].value;
    return NULL;
}

/* The group's SPEC is the sweep's syntax (docs/sweep.md) plus one addition:
 * "quick.name = value" replaces "name = value" under --quick. --scale multiplies
 * the measure (tests run tiny). The file is read by the shared reader with the
 * SPEC's rules, and written back line for line (dropped lines stay as blank
 * lines, so the sweep parser's messages name the lines of the file); the result
 * is parsed by the sweep's parser. command receives the spec's command. */
static char *preprocess_spec(const char *path, int quick, double scale, char *command, size_t command_len,
                             char *err, size_t errlen)
{
    grains_kv_doc doc;
    if (grains_kv_read_file(path, &grains_sweep_spec_syntax, &doc, err, errlen)) return NULL;
    size_t cap = 64;
    for (size_t k = 0; k < doc.n; ++k)
        cap += (doc.entry[k].key ? strlen(doc.entry[k].key) : 0) + (doc.entry[k].value ? strlen(doc.entry[k].value) : 0) +
               64 + (size_t)doc.entry[k].line - (k ? (size_t)doc.entry[k - 1].line : 0);
    char *out = malloc(cap);
    if (!out) {
        grains_kv_free(&doc);
        snprintf(err, errlen, "%s: out of memory", path);
        return NULL;
    }
    size_t used = 0;
    int line = 1;
    snprintf(command, command_len, "run");
    for (size_t k = 0; k < doc.n; ++k) {
        const grains_kv_entry *e = &doc.entry[k];
        for (; line < e->line; ++line) out[used++] = '\n';
        if (e->kind == GRAINS_KV_SECTION) {
            used += (size_t)snprintf(out + used, cap - used, "[%s]", e->key);
            continue;
        }
        if (e->kind == GRAINS_KV_TEXT) {
            used += (size_t)snprintf(out + used, cap - used, "%s", e->value);
            continue;
        }
        const char *key = e->key;
        if (!strncmp(key, "quick.", 6)) {
            if (!quick) continue;
            key += 6;
        } else if (quick) {
            char quick_key[256];
            snprintf(quick_key, sizeof quick_key, "quick.%.240s", key);
            if (grains_kv_find(&doc, quick_key)) continue;
        }
        if (!strcmp(key, "command")) snprintf(command, command_len, "%s", e->value);
        if (scale != 1.0 && !strcmp(key, "measure"))
            used += (size_t)snprintf(out + used, cap - used, "measure = %.6g", strtod(e->value, NULL) * scale);
        else
            used += (size_t)snprintf(out + used, cap - used, "%s = %s", key, e->value);
    }
    out[used++] = '\n';
    out[used] = '\0';
    grains_kv_free(&doc);
    return out;
}

static int load_spec(const char *path, int quick, double scale, rp_group *g, char *err, size_t errlen)
{
    char command[64];
    g->spec_text = preprocess_spec(path, quick, scale, command, sizeof command, err, errlen);
    if (!g->spec_text) return -1;
    g->has_references = strchr(g->spec_text, '@') != NULL;
    snprintf(g->command, sizeof g->command, "%s", !strcmp(command, "model") ? "model" : "run");
    if (!g->has_references) {
        /* bad presets are bad input: find out before anything runs */
        char why[512];
        if (grains_sweep_spec_parse_string_max(g->spec_text, path, RP_MAX_GROUP_RUNS, &g->spec, why, sizeof why)) {
            snprintf(err, errlen, "%s", why);
            return -1;
        }
    }
    return 0;
}

void rp_free_figure(rp_figure *fig)
{
    for (int k = 0; k < fig->ngroups; ++k) {
        free(fig->groups[k].spec_text);
        grains_sweep_spec_free(fig->groups[k].spec);
        fig->groups[k].spec_text = NULL;
        fig->groups[k].spec = NULL;
    }
}

static int parse_panel(char *spec, rp_panel *p)
{
    memset(p, 0, sizeof *p);
    p->ring = -1;
    char *save_tok = NULL;
    char *tok = strtok_r(spec, " \t", &save_tok);
    if (!tok) return -1;
    snprintf(p->kind, sizeof p->kind, "%s", tok);
    static const char *const kinds[] = {"pdf", "transform", "n6r", "density", "v2", "snapshot", "qlaw", "phase", NULL};
    int known = 0;
    for (int i = 0; kinds[i]; ++i) known |= !strcmp(kinds[i], p->kind);
    if (!known) return -1;
    while ((tok = strtok_r(NULL, " \t", &save_tok))) {
        char *eq = strchr(tok, '=');
        if (!eq) return -1;
        *eq = '\0';
        const char *key = tok;
        char *value = eq + 1;
        if (!strcmp(key, "groups")) {
            for (char *save = NULL, *gtok = strtok_r(value, ",", &save); gtok; gtok = strtok_r(NULL, ",", &save)) {
                if (p->ngroups >= 4) return -1;
                char *colon = strchr(gtok, ':');
                snprintf(p->styles[p->ngroups], sizeof p->styles[0], "%s", colon ? colon + 1 : "points");
                if (colon) *colon = '\0';
                snprintf(p->groups[p->ngroups++], sizeof p->groups[0], "%s", gtok);
            }
        } else if (!strcmp(key, "label")) {
            snprintf(p->label, sizeof p->label, "%s", value);
        } else if (!strcmp(key, "ring")) {
            if (!strcmp(value, "all")) p->ring = -2;
            else {
                /* a ring index 0 .. GRAINS_RINGS - 1: anything else names no table */
                char *end;
                long r = strtol(value, &end, 10);
                if (end == value || *end || r < 0 || r >= GRAINS_RINGS) return -1;
                p->ring = (int)r;
            }
        } else if (!strcmp(key, "slopes")) {
            for (char *save = NULL, *s = strtok_r(value, ",", &save); s && p->nslopes < 4; s = strtok_r(NULL, ",", &save))
                p->slopes[p->nslopes++] = strtod(s, NULL);
        } else if (!strcmp(key, "title")) {
            for (char *c = value; *c; ++c)
                if (*c == '_') *c = ' ';
            snprintf(p->title, sizeof p->title, "%s", value);
        } else if (!strcmp(key, "fit")) {
            /* the replicas' mean fitted line on a transform panel: one exponent or two regimes */
            if (strcmp(value, "one") && strcmp(value, "two")) return -1;
            snprintf(p->fit, sizeof p->fit, "%s", value);
        } else if (!strcmp(key, "scaled")) {
            /* a cooling gas: every sample scaled by its own sigma (the engine's scaled histogram) */
            if (strcmp(value, "yes") || strcmp(p->kind, "transform")) return -1;
            p->scaled = 1;
        } else if (!strcmp(key, "xrange")) {
            snprintf(p->xrange, sizeof p->xrange, "%s", value);
        } else if (!strcmp(key, "yrange")) {
            snprintf(p->yrange, sizeof p->yrange, "%s", value);
        } else {
            return -1;
        }
    }
    return p->ngroups ? 0 : -1;
}

/* layout = ROWS,COLS: gnuplot's multiplot grid and the image size (640 x 520 pixels a
 * panel), so each in 1 .. RP_MAX_PANELS, and room for every panel (a smaller grid would
 * draw panels over each other). */
static int check_layout(rp_figure *fig, const char *path, int line, char *err, size_t errlen)
{
    int rows = 0, cols = 0, used = 0;
    int ok = sscanf(fig->layout, "%d,%d%n", &rows, &cols, &used) == 2 && fig->layout[used] == '\0' && rows >= 1 &&
             rows <= RP_MAX_PANELS && cols >= 1 && cols <= RP_MAX_PANELS;
    if (!ok) {
        snprintf(err, errlen, "%s:%d: layout '%s' is not ROWS,COLS with each in 1 .. %d", path, line, fig->layout,
                 RP_MAX_PANELS);
        return -1;
    }
    if (rows * cols < fig->npanels) {
        if (line)
            snprintf(err, errlen, "%s:%d: layout %d,%d has room for %d panels, the figure has %d", path, line, rows,
                     cols, rows * cols, fig->npanels);
        else
            snprintf(err, errlen, "%s: the default layout %d,%d has room for %d panels, the figure has %d (add a "
                     "layout line)", path, rows, cols, rows * cols, fig->npanels);
        return -1;
    }
    return 0;
}

static int cmp_names(const void *a, const void *b) { return strcmp((const char *)a, (const char *)b); }

int rp_load_figure(const char *presets_dir, const char *name, int quick, double scale, rp_figure *fig,
                   char *err, size_t errlen)
{
    memset(fig, 0, sizeof *fig);
    snprintf(fig->name, sizeof fig->name, "%s", name);
    snprintf(fig->layout, sizeof fig->layout, "1,2");
    char path[RP_PATH];
    snprintf(path, sizeof path, "%s/%s/figure.conf", presets_dir, name);
    /* the shared reader: no sections, only `panel` may repeat, '#' is a comment
     * only at the start of a line (titles and captions may hold '#') */
    static const char *const no_sections[] = {NULL};
    static const char *const repeatable[] = {"panel", NULL};
    static const grains_kv_options figure_syntax = {no_sections, NULL, repeatable, 1};
    grains_kv_doc doc;
    if (grains_kv_read_file(path, &figure_syntax, &doc, err, errlen)) return -1;
    int layout_line = 0;
    for (size_t k = 0; k < doc.n; ++k) {
        const grains_kv_entry *e = &doc.entry[k];
        const char *key = e->key, *value = e->value;
        size_t room = 0;
        char *field = NULL;
        if (!strcmp(key, "label")) { field = fig->paper_label; room = sizeof fig->paper_label; }
        else if (!strcmp(key, "title")) { field = fig->title; room = sizeof fig->title; }
        else if (!strcmp(key, "caption")) { field = fig->caption; room = sizeof fig->caption; }
        else if (!strcmp(key, "choices")) { field = fig->choices; room = sizeof fig->choices; }
        else if (!strcmp(key, "layout")) { field = fig->layout; room = sizeof fig->layout; layout_line = e->line; }
        if (field) {
            if (strlen(value) >= room) {
                snprintf(err, errlen, "%s:%d: '%s' is longer than %zu bytes", path, e->line, key, room - 1);
                grains_kv_free(&doc);
                return -1;
            }
            snprintf(field, room, "%s", value);
        } else if (!strcmp(key, "panel")) {
            char *copy = strdup(value);
            int bad = !copy || fig->npanels >= RP_MAX_PANELS || parse_panel(copy, &fig->panels[fig->npanels]);
            free(copy);
            if (bad) {
                snprintf(err, errlen, "%s:%d: panel '%.200s' not understood (docs/reproduce.md)", path, e->line,
                         value);
                grains_kv_free(&doc);
                return -1;
            }
            ++fig->npanels;
        } else {
            snprintf(err, errlen, "%s:%d: unknown key '%s' (docs/reproduce.md)", path, e->line, key);
            grains_kv_free(&doc);
            return -1;
        }
    }
    grains_kv_free(&doc);
    if (check_layout(fig, path, layout_line, err, errlen)) return -1;
    /* every *.spec of the folder is a group named after the file */
    snprintf(path, sizeof path, "%s/%s", presets_dir, name);
    DIR *d = opendir(path);
    if (!d) {
        snprintf(err, errlen, "cannot open preset folder %s", path);
        return -1;
    }
    char names[RP_MAX_GROUPS][64];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len > 5 && len < 64 && !strcmp(e->d_name + len - 5, ".spec") && n < RP_MAX_GROUPS) {
            snprintf(names[n], 64, "%.*s", (int)(len - 5), e->d_name);
            ++n;
        }
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], cmp_names);
    for (int i = 0; i < n; ++i) {
        rp_group *g = &fig->groups[fig->ngroups++];
        snprintf(g->name, sizeof g->name, "%.63s", names[i]);
        snprintf(path, sizeof path, "%s/%s/%s.spec", presets_dir, name, names[i]);
        if (load_spec(path, quick, scale, g, err, errlen)) return -1;
    }
    for (int p = 0; p < fig->npanels; ++p)
        for (int k = 0; k < fig->panels[p].ngroups; ++k)
            if (!rp_find_group(fig, fig->panels[p].groups[k])) {
                snprintf(err, errlen, "preset %s: panel %d names group '%s' without a .spec file", name, p + 1,
                         fig->panels[p].groups[k]);
                return -1;
            }
    if (!fig->npanels || !fig->ngroups) {
        snprintf(err, errlen, "preset %s: needs at least one panel and one .spec file", name);
        return -1;
    }
    return 0;
}

rp_group *rp_find_group(rp_figure *fig, const char *name)
{
    for (int i = 0; i < fig->ngroups; ++i)
        if (!strcmp(fig->groups[i].name, name)) return &fig->groups[i];
    return NULL;
}

static int values_equal(const char *a, const char *b)
{
    char *ea, *eb;
    double x = strtod(a, &ea), y = strtod(b, &eb);
    if (*ea == '\0' && *eb == '\0' && ea != a && eb != b) return fabs(x - y) <= 1e-12 * fmax(fabs(x), fabs(y));
    return !strcmp(a, b);
}

int rp_select(const rp_context *ctx, const rp_group *g, const char *selector, int *out, int max)
{
    int n = 0;
    for (int i = 0; i < g->nruns; ++i) {
        const rp_run *r = &ctx->runs[g->runs[i]];
        int match = 1;
        char sel[256];
        snprintf(sel, sizeof sel, "%s", selector ? selector : "");
        for (char *save = NULL, *tok = strtok_r(sel, ",", &save); tok && match; tok = strtok_r(NULL, ",", &save)) {
            char *eq = strchr(tok, '=');
            if (!eq) { match = 0; break; }
            *eq = '\0';
            const char *v = rp_param_get(r->params, r->nparams, grains_kv_trim(tok));
            match = v && values_equal(v, grains_kv_trim(eq + 1));
        }
        if (match && n < max) out[n++] = g->runs[i];
    }
    return n;
}

/* "@group{k=v,...}:field" -> the field of summary.json of the one matching point,
 * averaged over its finished replicas */
static int resolve_reference(rp_context *ctx, rp_figure *fig, const char *ref, char *value, size_t len,
                             char *err, size_t errlen)
{
    char group[64] = "", selector[256] = "", field[64] = "";
    const char *brace = strchr(ref, '{'), *close = strchr(ref, '}'), *colon = strrchr(ref, ':');
    if (!brace || !close || !colon || close < brace || colon < close) goto bad;
    snprintf(group, sizeof group, "%.*s", (int)(brace - ref - 1), ref + 1);
    snprintf(selector, sizeof selector, "%.*s", (int)(close - brace - 1), brace + 1);
    snprintf(field, sizeof field, "%s", colon + 1);
    rp_group *g = rp_find_group(fig, group);
    if (!g || g->has_references) goto bad;
    int found[RP_MAX_GROUP_RUNS];
    int n = rp_select(ctx, g, selector, found, RP_MAX_GROUP_RUNS);
    if (n < 1) goto bad;
    for (int i = 1; i < n; ++i)
        if (!rp_same_point(&ctx->runs[found[0]], &ctx->runs[found[i]])) goto bad;
    rp_stat st = rp_field_stat(ctx, found, n, "summary", field);
    if (!isfinite(st.mean)) {
        snprintf(err, errlen, "%s: the run it names did not finish", ref);
        return -1;
    }
    snprintf(value, len, "%.6g", st.mean);
    return 0;
bad:
    snprintf(err, errlen, "figure %s: reference %s does not name exactly one point of a plain group", fig->name, ref);
    return -1;
}

int rp_instantiate_group(rp_context *ctx, rp_figure *fig, rp_group *g, char *err, size_t errlen)
{
    g->nruns = 0;
    if (g->has_references) {
        /* replace every @group{sel}:field by its number */
        size_t cap = strlen(g->spec_text) + 1024;
        char *text = malloc(cap);
        if (!text) return -1;
        size_t used = 0;
        for (const char *p = g->spec_text; *p;) {
            if (*p != '@') {
                if (used + 1 < cap) text[used++] = *p;
                ++p;
                continue;
            }
            size_t len = strcspn(p, " \t,\n");
            char ref[256], value[64];
            snprintf(ref, sizeof ref, "%.*s", (int)len, p);
            if (resolve_reference(ctx, fig, ref, value, sizeof value, err, errlen)) {
                free(text);
                return -1;
            }
            used += (size_t)snprintf(text + used, cap - used, "%s", value);
            p += len;
        }
        text[used] = '\0';
        char name[256];
        snprintf(name, sizeof name, "preset %s/%s", fig->name, g->name);
        grains_sweep_spec_free(g->spec);
        g->spec = NULL;
        int rc = grains_sweep_spec_parse_string_max(text, name, RP_MAX_GROUP_RUNS, &g->spec, err, errlen);
        free(text);
        if (rc) return -1;
    }
    snprintf(g->command, sizeof g->command, "%s", grains_sweep_spec_command(g->spec));
    const unsigned skip = rp_group_skip_tables(fig, g);
    grains_sweep_spec_set_analyze_skip_tables(g->spec, skip);
    size_t njobs = grains_sweep_spec_size(g->spec);
    for (size_t k = 0; k < njobs; ++k) {
        const grains_sweep_job *job = grains_sweep_spec_job(g->spec, k);
        int index = -1;
        for (int i = 0; i < ctx->nruns; ++i)
            if (!strcmp(ctx->runs[i].hash, job->id)) index = i;
        if (index < 0) {
            if (ctx->nruns >= RP_MAX_RUNS) {
                snprintf(err, errlen, "more than %d runs", RP_MAX_RUNS);
                return -1;
            }
            rp_run *run = &ctx->runs[ctx->nruns];
            memset(run, 0, sizeof *run);
            snprintf(run->command, sizeof run->command, "%s", g->command);
            snprintf(run->hash, sizeof run->hash, "%s", job->id);
            run->replica = job->replica;
            snprintf(run->dir, sizeof run->dir, "%s/workspace/%s", ctx->opt->out_dir, job->id);
            for (size_t a = 0; a < job->nsets && run->nparams < RP_MAX_PARAMS; ++a) {
                const char *eq = strchr(job->sets[a], '=');
                if (!eq) continue;
                rp_param *p = &run->params[run->nparams++];
                snprintf(p->name, sizeof p->name, "%.*s", (int)(eq - job->sets[a]), job->sets[a]);
                snprintf(p->value, sizeof p->value, "%s", eq + 1);
            }
            run->state = RP_PENDING;
            index = ctx->nruns++;
        }
        if (g->nruns >= RP_MAX_GROUP_RUNS) {
            /* never a silent cut: a figure drawn from part of its group is wrong */
            snprintf(err, errlen, "preset %s/%s: %zu runs, more than the %d a group can hold", fig->name, g->name,
                     njobs, RP_MAX_GROUP_RUNS);
            return -1;
        }
        ctx->runs[index].keep_scaled |= skip != RP_ANALYZE_SKIP_TABLES;
        g->runs[g->nruns++] = index;
    }
    return 0;
}

unsigned rp_group_skip_tables(const rp_figure *fig, const rp_group *g)
{
    for (int p = 0; p < fig->npanels; ++p)
        for (int k = 0; fig->panels[p].scaled && k < fig->panels[p].ngroups; ++k)
            if (!strcmp(fig->panels[p].groups[k], g->name)) return RP_ANALYZE_SKIP_TABLES & ~GRAINS_ANALYZE_TABLE_SCALED;
    return RP_ANALYZE_SKIP_TABLES;
}
