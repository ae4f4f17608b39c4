#include "test_support.h"


#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

const char *ts_cli(void)
{
    const char *other = getenv("GRAINS_TEST_CLI");
    return other && *other ? other : GRAINS_CLI;
}

int ts_run_cli(const char *args, char *err, size_t errlen)
{
    char errfile[256];
    snprintf(errfile, sizeof errfile, "%s/grains-test-stderr.%ld",
             getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", (long)getpid());
    const char *cli = ts_cli();
    size_t len = strlen(args) + strlen(cli) + 512;
    char *cmd = malloc(len);
    snprintf(cmd, len, "'%s' %s 2>'%s' </dev/null", cli, args, errfile);
    int status = system(cmd);
    free(cmd);
    if (err && errlen) {
        err[0] = '\0';
        FILE *f = fopen(errfile, "r");
        if (f) {
            size_t n = fread(err, 1, errlen - 1, f);
            err[n] = '\0';
            fclose(f);
        }
    }
    unlink(errfile);
    if (status == -1 || !WIFEXITED(status)) return -1;
    return WEXITSTATUS(status);
}

const char *ts_tmpdir(const char *tag)
{
    static char slots[16][512];
    static int next = 0;
    char *p = slots[next++ % 16];
    snprintf(p, 512, "%s/grains-test-%s-%ld-XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp",
             tag, (long)getpid());
    if (!mkdtemp(p)) return NULL;
    return p;
}

int ts_sh(const char *fmt, ...)
{
    char cmd[16384];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int st = system(cmd);
    return st == -1 || !WIFEXITED(st) ? -1 : WEXITSTATUS(st);
}

void ts_write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

void ts_rmtree(const char *path)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", path);
    if (system(cmd) != 0) fprintf(stderr, "warning: could not remove %s\n", path);
}

int ts_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

char *ts_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    size_t got = fread(buf, 1, (size_t)n, f);
    fclose(f);
    buf[got] = '\0';
    if (len) *len = got;
    return buf;
}

cJSON *ts_read_json(const char *dir, const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    char *text = ts_read_file(path, NULL);
    if (!text) return NULL;
    cJSON *j = cJSON_Parse(text);
    free(text);
    return j;
}

double ts_json_number(const cJSON *obj, const char *path)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", path);
    const cJSON *cur = obj;
    for (char *tok = strtok(buf, "."); tok && cur; tok = strtok(NULL, "."))
        cur = cJSON_GetObjectItemCaseSensitive(cur, tok);
    if (!cur || !cJSON_IsNumber(cur)) return NAN;
    return cur->valuedouble;
}

char *ts_summary_without_timing(const char *dir)
{
    cJSON *s = ts_read_json(dir, "summary.json");
    if (!s) fail_msg("no summary.json in %s", dir);
    cJSON_DeleteItemFromObject(s, "wall_seconds");
    cJSON_DeleteItemFromObject(s, "events_per_second");
    cJSON_DeleteItemFromObject(s, "collisions_per_second");
    char *text = cJSON_PrintUnformatted(s);
    cJSON_Delete(s);
    return text;
}

int ts_step_against_reference(grains_sim *sim, int index, int32_t *fi, int32_t *fj)
{
    int32_t ri, rj;
    double t_ref = ts_reference_next_event(sim, &ri, &rj);
    if (t_ref >= sim->next_driver_time - 1e-12) return 0;
    assert_int_equal(grains_sim_step_physical(sim, fi, fj), GRAINS_RUNNING);
    /* order the pair the same way */
    if (*fj >= 0 && *fi > *fj) { int32_t t = *fi; *fi = *fj; *fj = t; }
    if (*fi != ri || *fj != rj || fabs(sim->time - t_ref) > 1e-9 * (1.0 + fabs(t_ref)))
        fail_msg("event %d differs: engine (%d,%d) at %.17g, reference (%d,%d) at %.17g", index, *fi, *fj,
                 sim->time, ri, rj, t_ref);
    return 1;
}
