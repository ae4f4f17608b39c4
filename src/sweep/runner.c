/* Running a sweep: the folder layout, one run (the library calls of its
 * command and of the analysis), a local pool of worker processes, MPI ranks,
 * progress.
 *
 * DIR/
 *   .signac/config          signac project marker (schema_version = 2)
 *   .sweep/lock             held (flock) by the sweep running in DIR
 *   .sweep/tmp/<id>.<pid>/  a run in progress (emptied by the next sweep)
 *   workspace/<id>/         a finished run: statepoint.json,
 *                           signac_statepoint.json, signac_job_document.json
 *                           (summary.json's scalars), summary.json, data.h5,
 *                           analysis.json and tables
 *   results.tsv, summary.tsv
 *
 * A run is built in its temporary folder and renamed into workspace/ when
 * complete (rename(2) is atomic), so a run folder exists only when finished:
 * a rerun skips it, and a killed run leaves nothing but a temporary folder.
 */
#include "grains/sweep.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifdef GRAINS_HAVE_MPI
#include <mpi.h>
#endif

#include <cjson/cJSON.h>

#include "grains/analyze.h"
#include "grains/keyvalue.h"
#include "grains/model.h"
#include "grains/output.h"
#include "grains/run.h"
#include "grains/util.h"

#define PATH_LEN 4096

int grains_sweep_have_mpi(void)
{
#ifdef GRAINS_HAVE_MPI
    return 1;
#else
    return 0;
#endif
}

/* ---- files and folders ------------------------------------------------------- */

static int remove_tree(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) return errno == ENOENT ? 0 : -1;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        if (!d) return -1;
        struct dirent *e;
        char child[PATH_LEN];
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
            snprintf(child, sizeof child, "%s/%s", path, e->d_name);
            remove_tree(child);
        }
        closedir(d);
        return rmdir(path);
    }
    return unlink(path);
}

/* Atomically (grains_write_file_atomic); 0, or -1 with the message in err. */
static int write_text_file(const char *path, const char *text, char *err, size_t errlen)
{
    return grains_write_file_atomic(path, text, strlen(text), err, errlen);
}

/* The whole file (grains_kv_read_bytes, the one reader of whole files), or NULL. */
static char *read_text_file(const char *path)
{
    char *text, why[GRAINS_ERR_LEN];
    size_t len;
    return grains_kv_read_bytes(path, &text, &len, why, sizeof why) == 0 ? text : NULL;
}

/* DIR/signac_job_document.json: every scalar of DIR/summary.json (numbers, strings,
 * booleans and nulls, e.g. an error a run too short to block has not, at its top level; the parameters are the statepoint's), so that signac's
 * `project.find_jobs({"doc.temperature": ...})` and `job.doc` see a run's results.
 * 0, or -1 with the message in why. */
static int write_job_document(const char *dir, char *why, size_t whylen)
{
    char path[PATH_LEN + 96];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *text = read_text_file(path);
    cJSON *summary = text ? cJSON_Parse(text) : NULL, *doc = cJSON_CreateObject();
    free(text);
    int rc = -1;
    if (!summary || !doc) snprintf(why, whylen, "cannot read '%.400s'", path);
    else {
        const cJSON *item;
        int ok = 1;
        cJSON_ArrayForEach(item, summary) {
            if (!(cJSON_IsNumber(item) || cJSON_IsString(item) || cJSON_IsBool(item) || cJSON_IsNull(item))) continue;
            cJSON *copy = cJSON_Duplicate(item, 0);
            if (!copy || !cJSON_AddItemToObject(doc, item->string, copy)) ok = 0;
        }
        char *out = ok ? grains_json_print(doc) : NULL;
        snprintf(path, sizeof path, "%s/signac_job_document.json", dir);
        if (!out) snprintf(why, whylen, "cannot write '%.400s': out of memory", path);
        else rc = write_text_file(path, out, why, whylen);
        free(out);
    }
    cJSON_Delete(summary);
    cJSON_Delete(doc);
    return rc;
}

/* The last non-empty line of a log, for a one-line failure report. */
static void last_line(const char *path, char *buf, size_t len)
{
    buf[0] = '\0';
    char *text = read_text_file(path);
    if (!text) return;
    char *end = text + strlen(text);
    while (end > text && (end[-1] == '\n' || end[-1] == '\r' || end[-1] == ' ')) --end;
    *end = '\0';
    char *start = strrchr(text, '\n');
    start = start ? start + 1 : text;
    char *cr = strrchr(start, '\r'); /* a progress line overwritten in place */
    if (cr) start = cr + 1;
    snprintf(buf, len, "%s", start);
    free(text);
}

typedef struct sweep_paths {
    char dir[PATH_LEN], workspace[PATH_LEN], tmp[PATH_LEN], control[PATH_LEN];
} sweep_paths;

static int make_paths(sweep_paths *p, const char *dir, char *err, size_t errlen)
{
    if (strlen(dir) > GRAINS_OUTPUT_RUNS_DIR_MAX) /* its runs' folders would not fit (grains/output.h) */
        return grains_output_check_runs_dir(dir, err, errlen);
    snprintf(p->dir, sizeof p->dir, "%s", dir);
    snprintf(p->workspace, sizeof p->workspace, "%s/workspace", dir);
    snprintf(p->control, sizeof p->control, "%s/.sweep", dir);
    snprintf(p->tmp, sizeof p->tmp, "%s/.sweep/tmp", dir);
    return 0;
}

/* 1: finished (its folder holds this statepoint and is whole), 0: not yet (a
 * damaged folder is removed, said on stderr, and the run done again), -1: the
 * folder holds something else (message in err). */
static int run_finished(const sweep_paths *p, const grains_sweep_spec *spec, const grains_sweep_job *job,
                        char *err, size_t errlen)
{
    char path[PATH_LEN + 64], folder[PATH_LEN + 64];
    snprintf(folder, sizeof folder, "%s/%s", p->workspace, job->id);
    struct stat st;
    if (stat(folder, &st) != 0) return 0;
    snprintf(path, sizeof path, "%s/%s/statepoint.json", p->workspace, job->id);
    char *text = read_text_file(path);
    int same = text && !strcmp(text, job->statepoint);
    free(text);
    if (same) {
        char why[GRAINS_ERR_LEN];
        if (grains_sweep_run_intact(spec, job, folder, why, sizeof why)) return 1;
        grains_print_line(stderr, "grains sweep: run %s (point %zu, replica %ld) is damaged: %s; running it again", job->id,
                job->point + 1, job->replica, why);
        if (remove_tree(folder) != 0) {
            snprintf(err, errlen, "cannot remove the damaged run '%s': %s", folder, strerror(errno));
            return -1;
        }
        return 0;
    }
    snprintf(err, errlen, "'%s/%s' exists but does not hold the statepoint %s", p->workspace, job->id,
             job->statepoint);
    return -1;
}

/* ---- one run: the command, the analysis, the statepoint, the rename ----------- */

/* The job's command and analysis in this process: the library calls behind
 * `grains run|model --quiet --out DIR --set ...` (model: one process, --jobs 1:
 * the sweep's workers are the parallelism) and `grains analyze DIR --quiet`.
 * Returns 0, or -1 with what failed in why and, in log, the line the command
 * would have printed. */
static int run_in_process(const grains_sweep_spec *spec, const grains_sweep_job *job, const char *dir, int logfd,
                          char *why, size_t whylen)
{
    const char *command = grains_sweep_spec_command(spec);
    char err[GRAINS_ERR_LEN] = "";
    int rc = 0;
    if (!strcmp(command, "model")) {
        grains_model_params p;
        if (grains_params_apply_defaults(grains_model_param_table, &p, err, sizeof err) != 0) rc = 1;
        for (size_t k = 0; !rc && k < job->nsets; ++k)
            if (grains_params_set(grains_model_param_table, &p, job->sets[k], err, sizeof err) != 0) rc = 2;
        if (!rc && grains_model_resolve(&p, err, sizeof err) != 0) rc = 2;
        grains_model_exec_options mo = {.replicas = 1, .jobs = 1};
        if (!rc) rc = grains_model_execute(&p, dir, &mo, err, sizeof err);
    } else {
        grains_run_params p;
        grains_run_params_defaults(&p);
        for (size_t k = 0; !rc && k < job->nsets; ++k)
            if (grains_params_set(grains_run_param_table, &p, job->sets[k], err, sizeof err) != 0) rc = 2;
        if (!rc && grains_run_params_resolve(&p, err, sizeof err) != 0) rc = 2;
        grains_run_options ro = {.quiet = 1};
        if (!rc) rc = grains_run_execute(&p, dir, &ro, err, sizeof err);
    }
    char path[PATH_LEN + 96];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (rc == 0 && access(path, F_OK) != 0) {
        snprintf(why, whylen, "'%s' wrote no summary.json", command);
        return -1;
    }
    if (rc == 0 && grains_sweep_spec_analyze(spec)) {
        command = "analyze";
        grains_analyze_options ao = grains_analyze_defaults();
        ao.skip_tables = grains_sweep_spec_analyze_skip_tables(spec);
        rc = grains_analyze_dir(dir, &ao, NULL, err, sizeof err);
    }
    if (rc == 0) return 0;
    if (logfd >= 0) dprintf(logfd, "grains %s: %s\n", command, err);
    snprintf(why, whylen, "'%s' failed with status %d", command, rc);
    return -1;
}

/* What the job writes on stdout and stderr goes to logfd while fn runs. */
static int with_output_to(int logfd, int (*fn)(const grains_sweep_spec *, const grains_sweep_job *, const char *,
                                               int, char *, size_t),
                          const grains_sweep_spec *spec, const grains_sweep_job *job, const char *dir, char *why,
                          size_t whylen)
{
    fflush(NULL);
    int saved_out = logfd >= 0 ? dup(STDOUT_FILENO) : -1, saved_err = logfd >= 0 ? dup(STDERR_FILENO) : -1;
    if (saved_out >= 0 && saved_err >= 0) {
        dup2(logfd, STDOUT_FILENO);
        dup2(logfd, STDERR_FILENO);
    }
    int rc = fn(spec, job, dir, logfd, why, whylen);
    fflush(NULL);
    if (saved_out >= 0 && saved_err >= 0) {
        dup2(saved_out, STDOUT_FILENO);
        dup2(saved_err, STDERR_FILENO);
    }
    if (saved_out >= 0) close(saved_out);
    if (saved_err >= 0) close(saved_err);
    return rc;
}

/* Waits for pid; 0 if it exited with status 0, else -1 with what happened in why. */
static int wait_child(pid_t pid, const char *what, char *why, size_t whylen)
{
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) {
            snprintf(why, whylen, "waitpid: %s", strerror(errno));
            return -1;
        }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return 0;
    if (WIFSIGNALED(status)) snprintf(why, whylen, "'%s' killed by signal %d", what, WTERMSIG(status));
    else snprintf(why, whylen, "'%s' exited with status %d", what, WEXITSTATUS(status));
    return -1;
}

/* fork; the child dies with its parent (a killed sweep or worker leaves no
 * orphan writing into a temporary folder). Returns the pid (0 in the child), or
 * -1 with the message in why. */
static pid_t fork_tied(char *why, size_t whylen)
{
    pid_t parent = getpid();
    fflush(NULL); /* the child must not write the parent's buffers again */
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(why, whylen, "fork: %s", strerror(errno));
        return -1;
    }
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(127);
    }
    return pid;
}

/* fork + exec of an external grains, output into logfd. 0 or -1 with why. */
static int spawn_and_wait(const char *exe, char *const argv[], int logfd, char *why, size_t whylen)
{
    pid_t pid = fork_tied(why, whylen);
    if (pid < 0) return -1;
    if (pid == 0) {
        if (logfd >= 0) {
            dup2(logfd, STDOUT_FILENO);
            dup2(logfd, STDERR_FILENO);
        }
        execv(exe, argv);
        dprintf(STDERR_FILENO, "cannot execute '%s': %s\n", exe, strerror(errno));
        _exit(127);
    }
    return wait_child(pid, argv[1], why, whylen);
}

/* The job by an external grains binary (grains_sweep_options.grains_exe). */
static int run_external(const grains_sweep_spec *spec, const grains_sweep_job *job, const char *tmp, int logfd,
                        const char *exe, char *why, size_t whylen)
{
    const char *command = grains_sweep_spec_command(spec);
    size_t argc = 0;
    char **argv = calloc(2 * job->nsets + 12, sizeof *argv);
    if (!argv) {
        snprintf(why, whylen, "out of memory");
        return -1;
    }
    argv[argc++] = "grains";
    argv[argc++] = (char *)command;
    argv[argc++] = "--quiet";
    argv[argc++] = "--out";
    argv[argc++] = (char *)tmp;
    if (!strcmp(command, "model")) {
        /* the sweep's workers are the parallelism; one process per run */
        argv[argc++] = "--jobs";
        argv[argc++] = "1";
    }
    for (size_t k = 0; k < job->nsets; ++k) {
        argv[argc++] = "--set";
        argv[argc++] = job->sets[k];
    }
    argv[argc] = NULL;
    int rc = spawn_and_wait(exe, argv, logfd, why, whylen);
    char path[PATH_LEN + 96];
    snprintf(path, sizeof path, "%s/summary.json", tmp);
    if (rc == 0 && access(path, F_OK) != 0) {
        snprintf(why, whylen, "'%s' wrote no summary.json", command);
        rc = -1;
    }
    if (rc == 0 && grains_sweep_spec_analyze(spec)) {
        char tables[256];
        grains_analyze_tables_format(grains_sweep_spec_analyze_skip_tables(spec), tables, sizeof tables);
        char *analyze[] = {"grains", "analyze", (char *)tmp, "--quiet", "--tables", tables, NULL};
        rc = spawn_and_wait(exe, analyze, logfd, why, whylen);
    }
    free(argv);
    return rc;
}

/* The job in this process, or (isolate) in a forked child of it. */
static int run_here(const grains_sweep_spec *spec, const grains_sweep_job *job, const char *tmp, int logfd,
                    int isolate, char *why, size_t whylen)
{
    if (!isolate) return with_output_to(logfd, run_in_process, spec, job, tmp, why, whylen);
    pid_t pid = fork_tied(why, whylen);
    if (pid < 0) return -1;
    if (pid == 0) {
        char child_why[GRAINS_ERR_LEN];
        _exit(with_output_to(logfd, run_in_process, spec, job, tmp, child_why, sizeof child_why) == 0 ? 0 : 1);
    }
    return wait_child(pid, grains_sweep_spec_command(spec), why, whylen);
}

/* Run one job into DIR/.sweep/tmp/<id>.<pid> and rename it into place.
 * in_worker: this process is already a worker forked for this job (the local
 * pool), so opt->isolate needs no second fork. Returns 0 or 1 (failure reported
 * on stderr; the temporary folder is kept for inspection until the next sweep
 * in DIR). */
static int run_job(const sweep_paths *p, const grains_sweep_spec *spec, const grains_sweep_job *job,
                   const grains_sweep_options *opt, int in_worker)
{
    char tmp[PATH_LEN + 64], final_dir[PATH_LEN + 64], log[PATH_LEN + 96], path[PATH_LEN + 96];
    char why[GRAINS_ERR_LEN] = "";
    snprintf(tmp, sizeof tmp, "%s/%s.%ld", p->tmp, job->id, (long)getpid());
    snprintf(final_dir, sizeof final_dir, "%s/%s", p->workspace, job->id);
    snprintf(log, sizeof log, "%s/sweep.log", tmp);
    remove_tree(tmp);
    if (mkdir(tmp, 0777) != 0) {
        grains_print_line(stderr, "grains sweep: run %s: cannot create '%s': %s", job->id, tmp, strerror(errno));
        return 1;
    }
    /* the folder was just made: a file there now was planted (O_EXCL, O_NOFOLLOW) */
    int logfd = open(log, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    int rc = opt->grains_exe ? run_external(spec, job, tmp, logfd, opt->grains_exe, why, sizeof why)
                             : run_here(spec, job, tmp, logfd, opt->isolate && !in_worker, why, sizeof why);
    if (logfd >= 0) close(logfd);
    if (rc == 0) {
        snprintf(path, sizeof path, "%s/statepoint.json", tmp);
        int ok = write_text_file(path, job->statepoint, why, sizeof why) == 0;
        snprintf(path, sizeof path, "%s/signac_statepoint.json", tmp);
        ok = ok && write_text_file(path, job->statepoint, why, sizeof why) == 0;
        ok = ok && write_job_document(tmp, why, sizeof why) == 0;
        if (!ok) rc = -1;
    }
    if (rc != 0) {
        char tail[GRAINS_ERR_LEN];
        last_line(log, tail, sizeof tail);
        grains_print_line(stderr, "grains sweep: run %s (point %zu, replica %ld) failed: %s%s%s; its output is in %s",
                job->id, job->point + 1, job->replica, why, *tail ? ": " : "", tail, tmp);
        return 1;
    }
    struct stat st;
    if (stat(log, &st) == 0 && st.st_size == 0) unlink(log);
    if (rename(tmp, final_dir) != 0) {
        if ((errno == EEXIST || errno == ENOTEMPTY) && access(final_dir, F_OK) == 0) {
            remove_tree(tmp); /* finished meanwhile by another attempt: keep one */
            return 0;
        }
        grains_print_line(stderr, "grains sweep: run %s: cannot rename '%s' to '%s': %s", job->id, tmp, final_dir,
                strerror(errno));
        return 1;
    }
    return 0;
}

/* ---- progress ------------------------------------------------------------------ */

typedef struct progress {
    int enabled, tty;
    size_t total, already, done, failed, todo;
    double t0;
} progress;

static void progress_report(progress *pr, const grains_sweep_job *job, int failed)
{
    if (failed) ++pr->failed;
    else ++pr->done;
    if (!pr->enabled) return;
    double elapsed = grains_now_seconds() - pr->t0;
    size_t finished = pr->done + pr->failed;
    double left = finished ? elapsed / (double)finished * (double)(pr->todo - finished) : 0.0;
    fprintf(stderr, "%sgrains sweep: %zu/%zu runs done, %zu failed, %.1f s elapsed, about %.1f s left",
            pr->tty ? "\r" : "", pr->already + pr->done, pr->total, pr->failed, elapsed, left);
    if (pr->tty) fputs("   ", stderr);
    else fprintf(stderr, " (%s %s)\n", job->id, failed ? "failed" : "done");
    fflush(stderr);
}

static void progress_end(progress *pr)
{
    if (pr->enabled && pr->tty && pr->done + pr->failed > 0) fputc('\n', stderr);
}

/* ---- preparing DIR ----------------------------------------------------------------- */

typedef struct sweep_state {
    sweep_paths paths;
    int lock_fd;
    const grains_sweep_task *tasks;
    size_t *pending, npending; /* indices into tasks, in their order */
    progress pr;
} sweep_state;

static const grains_sweep_job *task_job(const grains_sweep_task *t) { return grains_sweep_spec_job(t->spec, t->job); }

/* Create the layout, take the lock, empty the temporary folders of earlier
 * interrupted sweeps and list the runs still to do. */
static int prepare(sweep_state *s, const grains_sweep_task *tasks, size_t ntasks, const char *dir,
                   const grains_sweep_options *opt, char *err, size_t errlen)
{
    s->lock_fd = -1;
    if (make_paths(&s->paths, dir, err, errlen) != 0) return -2; /* an unusable --out */
    char signac_dir[PATH_LEN + 16], lock[PATH_LEN + 16];
    snprintf(signac_dir, sizeof signac_dir, "%s/.signac", dir);
    if (grains_output_make_dir(s->paths.workspace, err, errlen) != 0) return -2; /* an unusable --out */
    /* the sweep's own folders are never links (a planted one would take the runs in
     * progress elsewhere); the workspace may be (signac allows it elsewhere) */
    if (grains_output_make_subdir(dir, ".sweep/tmp", err, errlen) != 0) return errno == ELOOP ? -2 : -1;
    if (grains_output_make_dir(signac_dir, err, errlen) != 0) return -1;
    snprintf(lock, sizeof lock, "%s/lock", s->paths.control);
    s->lock_fd = open(lock, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666); /* never through a link */
    if (s->lock_fd < 0) {
        int e = errno;
        char shown[256];
        if (e == ELOOP) {
            snprintf(err, errlen, "'%s' is a symbolic link that grains did not make (remove it)",
                     grains_path_shown(lock, shown, sizeof shown));
            return -2;
        }
        snprintf(err, errlen, "cannot open the sweep's lock '%s': %s", grains_path_shown(lock, shown, sizeof shown),
                 strerror(e));
        return grains_errno_is_resource(e) ? -1 : -2;
    }
    if (flock(s->lock_fd, LOCK_EX | LOCK_NB) != 0) {
        snprintf(err, errlen, "another grains sweep is running in '%s' (%s is locked)", dir, lock);
        return -1;
    }
    char config[PATH_LEN + 32];
    snprintf(config, sizeof config, "%s/config", signac_dir);
    if (access(config, F_OK) != 0) {
        if (write_text_file(config, "schema_version = 2\n", err, errlen) != 0) return -1;
    }
    DIR *d = opendir(s->paths.tmp);
    if (d) {
        struct dirent *e;
        char child[PATH_LEN + 300];
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
            snprintf(child, sizeof child, "%s/%s", s->paths.tmp, e->d_name);
            remove_tree(child);
        }
        closedir(d);
    }
    size_t n = ntasks;
    s->tasks = tasks;
    s->pending = malloc((n + 1) * sizeof *s->pending);
    if (!s->pending) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    s->npending = 0;
    for (size_t k = 0; k < n; ++k) {
        int f = run_finished(&s->paths, tasks[k].spec, task_job(&tasks[k]), err, errlen);
        if (f < 0) return -1;
        if (!f) s->pending[s->npending++] = k;
    }
    s->pr.enabled = !opt->quiet;
    s->pr.tty = isatty(STDERR_FILENO);
    s->pr.total = n;
    s->pr.already = n - s->npending;
    s->pr.todo = s->npending;
    s->pr.t0 = grains_now_seconds();
    if (s->pr.enabled && s->pr.already)
        grains_print_line(stderr, "grains sweep: %zu of %zu runs already finished in '%s'", s->pr.already, n, dir);
    return 0;
}

static void release(sweep_state *s)
{
    if (s->lock_fd >= 0) close(s->lock_fd); /* closing drops the flock */
    free(s->pending);
}

/* spec: the one SPEC whose tables are written (NULL: none, the caller aggregates) */
static int finish(sweep_state *s, const grains_sweep_spec *spec, char *err, size_t errlen)
{
    progress_end(&s->pr);
    if (spec && grains_sweep_aggregate(spec, s->paths.dir, err, errlen) != 0) return 1;
    if (s->pr.failed) {
        snprintf(err, errlen, "%zu of %zu runs failed (rerun the sweep to retry them)", s->pr.failed, s->pr.total);
        return 1;
    }
    return 0;
}

/* ---- local pool --------------------------------------------------------------- */

static int sweep_local(const grains_sweep_task *tasks, size_t ntasks, const grains_sweep_spec *spec, const char *dir,
                       const grains_sweep_options *opt, char *err, size_t errlen)
{
    sweep_state s;
    memset(&s, 0, sizeof s);
    int prc = prepare(&s, tasks, ntasks, dir, opt, err, errlen);
    if (prc != 0) {
        release(&s);
        return prc == -2 ? 2 : 1;
    }
    long workers = opt->jobs > 0 ? opt->jobs : sysconf(_SC_NPROCESSORS_ONLN);
    if (workers < 1) workers = 1;
    if ((size_t)workers > s.npending) workers = (long)s.npending;
    pid_t *pid = calloc((size_t)workers + 1, sizeof *pid);
    size_t *slot_job = calloc((size_t)workers + 1, sizeof *slot_job);
    if (!pid || !slot_job) {
        free(pid);
        free(slot_job);
        release(&s);
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    size_t next = 0;
    long running = 0;
    pid_t self = getpid();
    while (next < s.npending || running > 0) {
        for (long w = 0; w < workers && next < s.npending; ++w) {
            if (pid[w] > 0) continue;
            fflush(NULL); /* the child must not write the parent's buffers again */
            pid_t child = fork();
            if (child < 0) break; /* retried when a worker finishes */
            if (child == 0) {
                prctl(PR_SET_PDEATHSIG, SIGKILL);
                if (getppid() != self) _exit(1);
                const grains_sweep_task *t = &tasks[s.pending[next]];
                _exit(run_job(&s.paths, t->spec, task_job(t), opt, 1));
            }
            pid[w] = child;
            slot_job[w] = s.pending[next++];
            ++running;
        }
        if (running == 0) {
            snprintf(err, errlen, "cannot fork a worker: %s", strerror(errno));
            break;
        }
        int status;
        pid_t done = waitpid(-1, &status, 0);
        if (done < 0) {
            if (errno == EINTR) continue;
            snprintf(err, errlen, "waitpid: %s", strerror(errno));
            break;
        }
        for (long w = 0; w < workers; ++w) {
            if (pid[w] != done) continue;
            const grains_sweep_job *job = task_job(&tasks[slot_job[w]]);
            int ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
            if (WIFSIGNALED(status))
                grains_print_line(stderr, "grains sweep: run %s (point %zu, replica %ld): worker killed by signal %d",
                        job->id, job->point + 1, job->replica, WTERMSIG(status));
            progress_report(&s.pr, job, !ok);
            pid[w] = 0;
            --running;
        }
    }
    int rc = 1;
    if (next == s.npending && running == 0) rc = finish(&s, spec, err, errlen);
    free(pid);
    free(slot_job);
    release(&s);
    return rc;
}

/* ---- MPI: rank 0 schedules, the other ranks run jobs ------------------------------- */

/* 1 in a process that mpirun started as one of several ranks (with or without MPI
 * built in: without it, K copies of a local sweep would only fight over DIR's lock). */
static int launched_by_mpirun(void)
{
    const char *size = getenv("OMPI_COMM_WORLD_SIZE");
    return size && atoi(size) > 1;
}

#ifdef GRAINS_HAVE_MPI

enum { TAG_READY = 1, TAG_JOB = 2 };

#if defined(__SANITIZE_ADDRESS__)
/* LeakSanitizer hook, read at exit: Open MPI keeps allocations from MPI_Init to the end
 * of the process (in its dlopen'ed components, so no suppression pattern can name
 * them). Leak checking is skipped only in processes started by mpirun; every other
 * process, including the local-mode sweep, is still checked. */
int __lsan_is_turned_off(void);
int __lsan_is_turned_off(void) { return launched_by_mpirun(); }
#endif

static void finalize_mpi(void)
{
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
}

/* Wait for a request without spinning a core (Open MPI's blocking calls poll,
 * and idle ranks would slow down the working ones on a shared machine). */
static void wait_gently(MPI_Request *req)
{
    int done = 0;
    struct timespec pause = {0, 2000000};
    for (;;) {
        MPI_Test(req, &done, MPI_STATUS_IGNORE);
        if (done) return;
        nanosleep(&pause, NULL);
    }
}

static int sweep_mpi(const grains_sweep_task *tasks, size_t ntasks, const grains_sweep_spec *spec, const char *dir,
                     const grains_sweep_options *opt, char *err, size_t errlen)
{
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
        MPI_Init(NULL, NULL);
        atexit(finalize_mpi);
    }
    int rank, size;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    MPI_Request req;
    int setup_ok = 1, rc = 1;
    if (rank == 0) {
        sweep_state s;
        memset(&s, 0, sizeof s);
        setup_ok = prepare(&s, tasks, ntasks, dir, opt, err, errlen) == 0;
        MPI_Ibcast(&setup_ok, 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
        wait_gently(&req);
        if (setup_ok) {
            size_t next = 0;
            int active = size - 1;
            struct timespec pause = {0, 2000000};
            while (active > 0) {
                int flag = 0;
                MPI_Status st;
                MPI_Iprobe(MPI_ANY_SOURCE, TAG_READY, MPI_COMM_WORLD, &flag, &st);
                if (!flag) {
                    nanosleep(&pause, NULL);
                    continue;
                }
                int msg[2]; /* the task just finished (-1: none) and its status */
                MPI_Recv(msg, 2, MPI_INT, st.MPI_SOURCE, TAG_READY, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
                if (msg[0] >= 0) progress_report(&s.pr, task_job(&tasks[msg[0]]), msg[1] != 0);
                int job = -1;
                if (next < s.npending) job = (int)s.pending[next++];
                else --active;
                MPI_Send(&job, 1, MPI_INT, st.MPI_SOURCE, TAG_JOB, MPI_COMM_WORLD);
            }
            rc = finish(&s, spec, err, errlen);
        }
        release(&s);
    } else {
        MPI_Ibcast(&setup_ok, 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
        wait_gently(&req);
        if (setup_ok) {
            sweep_paths paths;
            make_paths(&paths, dir, err, errlen);
            int msg[2] = {-1, 0};
            for (;;) {
                MPI_Send(msg, 2, MPI_INT, 0, TAG_READY, MPI_COMM_WORLD);
                int job;
                MPI_Irecv(&job, 1, MPI_INT, 0, TAG_JOB, MPI_COMM_WORLD, &req);
                wait_gently(&req);
                if (job < 0) break;
                fflush(NULL);
                msg[0] = job;
                msg[1] = run_job(&paths, tasks[job].spec, task_job(&tasks[job]), opt, 0);
            }
        }
    }
    /* every rank returns the sweep's status, so mpirun's exit status is it */
    MPI_Ibcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
    wait_gently(&req);
    if (rank != 0 && rc != 0) snprintf(err, errlen, "the sweep failed (rank 0 reports why)");
    return rc;
}

#endif

/* The tasks in one pool (local or MPI); spec: the SPEC whose tables are written at the
 * end, or NULL. */
static int run_tasks(const grains_sweep_task *tasks, size_t ntasks, const grains_sweep_spec *spec, const char *dir,
                     const grains_sweep_options *opt, char *err, size_t errlen)
{
    grains_sweep_options defaults = {0};
    if (!opt) opt = &defaults;
    err[0] = '\0';
#ifdef GRAINS_HAVE_MPI
    if (launched_by_mpirun()) return sweep_mpi(tasks, ntasks, spec, dir, opt, err, errlen);
#else
    if (launched_by_mpirun()) {
        snprintf(err, errlen, "this grains was built without MPI: run the sweep without mpirun (--jobs N)");
        return 1;
    }
#endif
    return sweep_local(tasks, ntasks, spec, dir, opt, err, errlen);
}

int grains_sweep_run(const grains_sweep_spec *spec, const char *dir, const grains_sweep_options *opt,
                     char *err, size_t errlen)
{
    size_t n = grains_sweep_spec_size(spec);
    grains_sweep_task *tasks = malloc((n + 1) * sizeof *tasks);
    if (!tasks) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    for (size_t k = 0; k < n; ++k) tasks[k] = (grains_sweep_task){.spec = spec, .job = k};
    int rc = run_tasks(tasks, n, spec, dir, opt, err, errlen);
    free(tasks);
    return rc;
}

int grains_sweep_run_tasks(const grains_sweep_task *tasks, size_t ntasks, const char *dir,
                           const grains_sweep_options *opt, char *err, size_t errlen)
{
    return run_tasks(tasks, ntasks, NULL, dir, opt, err, errlen);
}
