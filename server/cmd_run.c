/* hertzchain — `hertzchaind run SPEC.json --out DIR [--quiet]`: one job
 * spec run in this process, its streams written to DIR as they come.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Files: DIR/spec.json (the spec with every default filled in),
 * DIR/series.csv, DIR/ke_density.csv and DIR/grain_velocities.csv (when
 * those streams are recorded), DIR/curves/<name>.csv (analyses), and
 * DIR/results.json, which is written last, through a temporary file and a
 * rename: its presence means the run succeeded.  The outputs of an earlier
 * run in DIR (results.json first) are removed before anything else is
 * written, so a failed run never leaves a results.json behind, nor a
 * stream that is not its own.
 *
 * For the daemon's Slurm executor (jobs/run_files.h):
 *  --checkpoint-every S  every S wall seconds the streams are flushed and
 *      fsync'ed and DIR/checkpoint.bin (the daemon's checkpoint format,
 *      jobs/checkpoint.h, with the streams' lengths) replaces the last one;
 *      a run started again on DIR (a requeued or preempted Slurm job) cuts
 *      the streams back to those lengths and resumes from it, so that its
 *      outputs are bit-identical to an uninterrupted run's.  A checkpoint of
 *      another spec, or one that does not load (another build), is ignored:
 *      the run starts over.
 *  --import-files  also DIR/rows.bin (every row the daemon's store would
 *      hold, with its step), DIR/curves.json (the curves as the daemon
 *      stores them) and DIR/progress.json, rewritten atomically about once a
 *      second while the run goes on.
 *
 * Exit codes (common/exit_codes.h, the client's): 0 success, 1 failed run,
 * 2 invalid spec or usage, 3 I/O error writing DIR.
 */
#include <dirent.h>
#include <errno.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "common/clock.h"
#include "common/textbuf.h"
#include "commands.h"
#include "hertzchain/analysis.h"
#include "hertzchain/sim.h"
#include "hertzchain/spec.h"
#include "jobs/checkpoint.h"
#include "jobs/run_files.h"
#include "json/json_build.h"
#include "json/spec_json.h"

/* Specs are small; anything larger than this is not a spec. */
#define SPEC_MAX_BYTES (16u << 20)
#define PATH_LEN 4096

/* Everything the sink callbacks write to; owned by hc_cmd_run. */
typedef struct run_ctx {
    const char *out_dir;
    FILE *series;                   /* NULL when the stream is off */
    FILE *ke_density;
    FILE *grain_velocities;
    hc_collector *collector;        /* NULL without analyses */
    const hc_sim *sim;              /* for hc_sim_sample_purpose */
    hc_series_envelope env;         /* vmax since the last stored row */
    /* The first write error, reported after the run stops. */
    int io_errno;
    char io_path[PATH_LEN + 32];
    /* Progress display. */
    bool quiet, tty, progress_shown;
    double last_progress_s;
    /* --import-files: the rows log and the progress file. */
    bool import_files;
    FILE *rows;
    double last_progress_file_s;
    /* --checkpoint-every: the interval, the last one's time, the blob. */
    double checkpoint_every_s;
    double last_checkpoint_s;
    hc_job_ckpt ckpt;
    char spec_hash[65];
    bool series_stored;             /* the daemon stores a series */
    const hc_spec *spec;
    struct timespec cpu0;           /* process CPU time at start */
} run_ctx;

/* Remember the first I/O failure (errno of the failed call) on path. */
static void note_io_error(run_ctx *c, const char *path)
{
    if (c->io_errno)
        return;
    c->io_errno = errno ? errno : EIO;
    snprintf(c->io_path, sizeof c->io_path, "%s", path);
}

/* Read all of a file (or stdin for "-") into a new NUL-terminated buffer
 * that the caller frees.  NULL with errno set on failure. */
static char *read_all(const char *path, size_t *len)
{
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (!f)
        return NULL;
    hc__textbuf b;
    hc__textbuf_init(&b, SPEC_MAX_BYTES);
    char chunk[4096];
    size_t got;
    errno = 0;
    while ((got = fread(chunk, 1, sizeof chunk, f)) > 0)
        if (!hc__textbuf_append(&b, chunk, got))
            break;
    /* fread leaves errno of the failed read (EISDIR for a directory). */
    int failed = ferror(f), read_errno = errno ? errno : EIO;
    if (f != stdin)
        fclose(f);
    if (b.failed || failed) {
        hc__textbuf_finish(&b);
        errno = b.over_max ? EFBIG : b.failed ? ENOMEM : read_errno;
        return NULL;
    }
    return hc__textbuf_take(&b, len);
}

/* mkdir -p: create dir and its missing parents.  0 or -1 with errno. */
static int make_dirs(const char *dir)
{
    char p[PATH_LEN];
    if (snprintf(p, sizeof p, "%s", dir) >= (int)sizeof p) {
        errno = ENAMETOOLONG;
        return -1;
    }
    for (char *s = p + 1; *s; s++) {
        if (*s != '/')
            continue;
        *s = '\0';
        if (mkdir(p, 0777) != 0 && errno != EEXIST)
            return -1;
        *s = '/';
    }
    if (mkdir(p, 0777) != 0 && errno != EEXIST)
        return -1;
    struct stat st;
    if (stat(p, &st) != 0)
        return -1;
    if (!S_ISDIR(st.st_mode)) {
        errno = ENOTDIR;
        return -1;
    }
    return 0;
}

/* dir/name into out, one '/' between them however many dir ends with
 * ("out/" gives "out/results.json", "/" gives "/results.json"); -1 (errno
 * ENAMETOOLONG) when it does not fit, so that a truncated path is never
 * opened. */
static int join(char out[PATH_LEN], const char *dir, const char *name)
{
    size_t len = strlen(dir);
    while (len > 1 && dir[len - 1] == '/')
        len--;
    int n = snprintf(out, PATH_LEN, "%.*s%s%s", (int)len, dir,
                     len && dir[len - 1] == '/' ? "" : "/", name);
    if (n < 0 || n >= PATH_LEN) {
        errno = ENAMETOOLONG;
        return -1;
    }
    return 0;
}

/* Open DIR/name for writing with a large buffer; NULL with the error noted. */
static FILE *open_out(run_ctx *c, const char *name)
{
    char path[PATH_LEN];
    if (join(path, c->out_dir, name) != 0) {
        note_io_error(c, c->out_dir);
        return NULL;
    }
    FILE *f = fopen(path, "w");
    if (!f) {
        note_io_error(c, path);
        return NULL;
    }
    setvbuf(f, NULL, _IOFBF, 1u << 20);
    return f;
}

/* Flush and close one output; a failure is noted.  Accepts NULL. */
static void close_out(run_ctx *c, FILE **f, const char *name)
{
    if (!*f)
        return;
    int bad = ferror(*f);
    if (fclose(*f) != 0 || bad) {
        char path[PATH_LEN];
        join(path, c->out_dir, name);
        note_io_error(c, path);
    }
    *f = NULL;
}

/* Write one series row; numbers as %.17g so that they read back exactly. */
static int sink_series(void *ctx, const hc_sample *sample)
{
    run_ctx *c = ctx;
    /* The same rows as the daemon stores: the store clock's samples, with
     * vmax the envelope since the previous one; the analyses get theirs. */
    unsigned why = hc_sim_sample_purpose(c->sim, HC_STREAM_SERIES,
                                         sample->step);
    hc_sample row;
    const hc_sample *s = &row;
    bool stored = (c->series || (c->rows && c->series_stored)) &&
                  hc_series_envelope_push(&c->env, sample,
                                          (why & HC_PURPOSE_STORE) != 0, &row);
    if (stored && c->rows) {
        double r[12] = {s->t_us, s->kinetic_j, s->potential_j, s->total_j,
                        s->vmax_mm_us, (double)s->vmax_grain,
                        (double)s->contacts_grain_grain,
                        (double)s->contacts_grain_wall, s->force_left,
                        s->force_right, s->impulse_left, s->impulse_right};
        if (hc_run_rows_put(c->rows, HC_STORE_STREAM_SERIES, sample->step, r,
                            12) != 0) {
            char path[PATH_LEN];
            join(path, c->out_dir, HC_RUN_ROWS_FILE);
            note_io_error(c, path);
            return 1;
        }
    }
    if (stored && c->series &&
        fprintf(c->series,
                "%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%d,%.17g,%.17g,%.17g,"
                "%.17g\n",
                s->t_us, s->kinetic_j, s->potential_j, s->total_j,
                s->vmax_mm_us, s->vmax_grain, s->contacts_grain_grain,
                s->contacts_grain_wall, s->force_left, s->force_right,
                s->impulse_left, s->impulse_right) < 0) {
        char path[PATH_LEN];
        join(path, c->out_dir, "series.csv");
        note_io_error(c, path);
        return 1;
    }
    if (c->collector && (why & HC_PURPOSE_ANALYSE) &&
        hc_collector_series(c->collector, sample) != 0)
        return 1;
    return 0;
}

/* Write a row of t_us and count values. */
static int write_vector_row(FILE *f, double t_us, const double *v,
                            size_t count)
{
    if (fprintf(f, "%.17g", t_us) < 0)
        return -1;
    for (size_t i = 0; i < count; i++)
        if (fprintf(f, ",%.17g", v[i]) < 0)
            return -1;
    return fputc('\n', f) == EOF ? -1 : 0;
}

/* Write a KE-density or listed-grain row to its CSV (the late-window and
 * grain-energy streams only feed the analyses) and pass every stream to the
 * collector. */
static int sink_vector(void *ctx, hc_stream stream, int64_t step, double t_us,
                       const double *values, size_t count)
{
    run_ctx *c = ctx;
    FILE *f = NULL;
    const char *name = NULL;
    unsigned why = hc_sim_sample_purpose(c->sim, stream, step);
    if (!(why & HC_PURPOSE_STORE)) {
        /* analysed only */
    } else if (stream == HC_STREAM_KE_DENSITY) {
        f = c->ke_density;
        name = "ke_density.csv";
    } else if (stream == HC_STREAM_GRAIN_VELOCITIES) {
        f = c->grain_velocities;
        name = "grain_velocities.csv";
    }
    if (f && write_vector_row(f, t_us, values, count) != 0) {
        char path[PATH_LEN];
        join(path, c->out_dir, name);
        note_io_error(c, path);
        return 1;
    }
    /* The rows the daemon stores: every store-clock sample of the KE
     * density, listed-grain and (when kept) late-window streams, as its
     * pool's sink does (t_us, then the values). */
    if (c->rows && (why & HC_PURPOSE_STORE) && stream >= HC_STREAM_KE_DENSITY
        && stream <= HC_STREAM_LATE_VELOCITIES) {
        double stackbuf[257];
        double *row = count + 1 <= 257 ? stackbuf
                                       : malloc((count + 1) * sizeof *row);
        int bad = !row;
        if (row) {
            row[0] = t_us;
            memcpy(row + 1, values, count * sizeof *values);
            bad = hc_run_rows_put(c->rows, (int)stream, step, row, count + 1);
            if (row != stackbuf)
                free(row);
        }
        if (bad) {
            char path[PATH_LEN];
            join(path, c->out_dir, HC_RUN_ROWS_FILE);
            note_io_error(c, path);
            return 1;
        }
    }
    if (c->collector && (why & HC_PURPOSE_ANALYSE) &&
        hc_collector_vector(c->collector, stream, step, t_us, values, count))
        return 1;
    return 0;
}

/* The process's CPU seconds since the run started. */
static double cpu_seconds(const run_ctx *c)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)(t.tv_sec - c->cpu0.tv_sec) +
           1e-9 * (double)(t.tv_nsec - c->cpu0.tv_nsec);
}

/* The engine's progress as the daemon stores it. */
static hc_job_progress job_progress(const hc_progress *p)
{
    hc_job_progress j = {p->step, p->steps_total, p->fraction, p->t_us,
                         p->steps_per_second, p->eta_seconds,
                         p->energy_rel_error};
    return j;
}

/* DIR/progress.json, atomically.  0 or -1 with the error noted. */
static int write_progress_file(run_ctx *c, const hc_progress *p)
{
    hc_run_progress rp;
    rp.p = job_progress(p);
    rp.cpu_s = cpu_seconds(c);
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    rp.written_us = (int64_t)now.tv_sec * 1000000 + now.tv_nsec / 1000;
    if (hc_run_progress_write(c->out_dir, &rp) != 0) {
        char path[PATH_LEN];
        join(path, c->out_dir, HC_RUN_PROGRESS_FILE);
        note_io_error(c, path);
        return -1;
    }
    return 0;
}

/* The tracked files in hc_run_tracked_files order (NULL when unused). */
static void tracked(run_ctx *c, FILE *files[HC_RUN_TRACKED_FILES])
{
    files[0] = c->rows;
    files[1] = c->series;
    files[2] = c->ke_density;
    files[3] = c->grain_velocities;
}

/* A checkpoint at this progress call: the streams flushed and fsync'ed
 * first, their lengths recorded, then checkpoint.bin replaced (fsync'ed,
 * renamed), so that it never names rows that are not on disk.  0 or -1
 * with the error noted. */
static int write_checkpoint(run_ctx *c, const hc_sim *sim,
                            const hc_progress *p)
{
    hc_run_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    FILE *files[HC_RUN_TRACKED_FILES];
    tracked(c, files);
    for (int i = 0; i < HC_RUN_TRACKED_FILES; i++) {
        ck.lengths[i] = -1;
        if (!files[i])
            continue;
        off_t at;
        if (fflush(files[i]) != 0 || fsync(fileno(files[i])) != 0 ||
            (at = ftello(files[i])) < 0) {
            char path[PATH_LEN];
            join(path, c->out_dir, hc_run_tracked_files[i]);
            note_io_error(c, path);
            return -1;
        }
        ck.lengths[i] = (int64_t)at;
    }
    hc_error err;
    if (hc_job_checkpoint_build(&c->ckpt, sim, c->collector, &c->env, &err)
        != HC_OK) {
        errno = ENOMEM;
        note_io_error(c, "the checkpoint");
        return -1;
    }
    memcpy(ck.spec_hash, c->spec_hash, sizeof ck.spec_hash);
    ck.step = p->step;
    ck.progress = job_progress(p);
    ck.blob = c->ckpt.data;
    ck.blob_size = c->ckpt.used;
    if (hc_run_checkpoint_write(c->out_dir, &ck) != 0) {
        char path[PATH_LEN];
        join(path, c->out_dir, HC_RUN_CHECKPOINT_FILE);
        note_io_error(c, path);
        return -1;
    }
    return 0;
}

/* Progress on stderr: one updating line on a terminal (5 a second at
 * most), plain lines elsewhere (one a second at most), nothing when quiet.
 * The last call (the run's end) is always shown. */
static int sink_progress(void *ctx, struct hc_sim *sim, const hc_progress *p)
{
    run_ctx *c = ctx;
    double now = hc__now_monotonic();
    bool last = p->step >= p->steps_total;
    if (c->checkpoint_every_s > 0 && !last &&
        now - c->last_checkpoint_s >= c->checkpoint_every_s) {
        c->last_checkpoint_s = now;
        if (write_checkpoint(c, sim, p) != 0)
            return 1;
    }
    if (c->import_files && (last || now - c->last_progress_file_s >= 1.0)) {
        c->last_progress_file_s = now;
        if (write_progress_file(c, p) != 0)
            return 1;
    }
    if (c->quiet)
        return 0;
    if (!last && now - c->last_progress_s < (c->tty ? 0.2 : 1.0))
        return 0;
    c->last_progress_s = now;
    char line[256];
    snprintf(line, sizeof line,
             "hertzchaind: %5.1f%%  t = %.6g us  step %lld/%lld  %.3g "
             "steps/s  eta %.1f s  energy error %.2e",
             100.0 * p->fraction, p->t_us, (long long)p->step,
             (long long)p->steps_total, p->steps_per_second, p->eta_seconds,
             p->energy_rel_error);
    if (c->tty)
        fprintf(stderr, "\r%s\033[K", line);
    else
        fprintf(stderr, "%s\n", line);
    fflush(stderr);
    c->progress_shown = true;
    return 0;
}

/* End the updating progress line before anything else goes to stderr. */
static void end_progress_line(run_ctx *c)
{
    if (c->tty && c->progress_shown) {
        fputc('\n', stderr);
        c->progress_shown = false;
    }
}

/* Header of a CSV from column names. */
static int write_header(FILE *f, const char *const *cols, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (fprintf(f, "%s%s", i ? "," : "", cols[i]) < 0)
            return -1;
    return fputc('\n', f) == EOF ? -1 : 0;
}

/* Open the stream files the run's actual plan records and write their
 * header rows.  0, or -1 with the error noted. */
static int open_streams(run_ctx *c, const hc_sim *sim)
{
    const hc_record_plan *plan = hc_sim_plan(sim);
    const hc_system *sys = hc_sim_system(sim);
    if (c->import_files) {
        if (!(c->rows = open_out(c, HC_RUN_ROWS_FILE)))
            return -1;
        if (hc_run_rows_begin(c->rows) != 0)
            goto failed;
    }
    if (plan->series_every_us > 0) {
        size_t n;
        const char *const *cols = hc_sample_columns(&n);
        if (!(c->series = open_out(c, "series.csv")))
            return -1;
        if (write_header(c->series, cols, n))
            goto failed;
    }
    if (plan->ke_density_every_us > 0) {
        if (!(c->ke_density = open_out(c, "ke_density.csv")))
            return -1;
        if (fputs("t_us", c->ke_density) == EOF)
            goto failed;
        /* g<i>_ke_fraction: grain i's kinetic energy over the total
         * energy E (dimensionless), the stream's name for it in the API. */
        for (int i = 1; i <= sys->n; i++)
            if (fprintf(c->ke_density, ",g%d_ke_fraction", i) < 0)
                goto failed;
        if (fputc('\n', c->ke_density) == EOF)
            goto failed;
    }
    if (plan->n_grains > 0 && plan->grains_every_us > 0) {
        if (!(c->grain_velocities = open_out(c, "grain_velocities.csv")))
            return -1;
        if (fputs("t_us", c->grain_velocities) == EOF)
            goto failed;
        for (int i = 0; i < plan->n_grains; i++)
            if (fprintf(c->grain_velocities, ",v%d_mm_us", plan->grains[i]) < 0)
                goto failed;
        if (fputc('\n', c->grain_velocities) == EOF)
            goto failed;
    }
    return 0;
failed:
    note_io_error(c, c->out_dir);
    return -1;
}

/* Write a JSON document to DIR/name atomically: a temporary file in DIR,
 * flushed to disk, then renamed over name.  0 or -1 with the error noted. */
static int write_json_atomic(run_ctx *c, const char *name, const json_t *doc)
{
    char path[PATH_LEN], tmp[PATH_LEN + 32];
    join(path, c->out_dir, name);
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (!f) {
        note_io_error(c, tmp);
        return -1;
    }
    /* Shortest round-trip reals (json_build.h), as the daemon stores them. */
    char *text = hc__json_dumps_shortest(doc, JSON_INDENT(2));
    int rc = text && fputs(text, f) != EOF ? 0 : -1;
    free(text);
    if (rc == 0 && fputc('\n', f) == EOF)
        rc = -1;
    if (rc == 0 && fflush(f) != 0)
        rc = -1;
    if (rc == 0 && fsync(fileno(f)) != 0)
        rc = -1;
    if (rc != 0)
        note_io_error(c, tmp);
    if (fclose(f) != 0 && rc == 0) {
        note_io_error(c, tmp);
        rc = -1;
    }
    if (rc == 0 && rename(tmp, path) != 0) {
        note_io_error(c, path);
        rc = -1;
    }
    if (rc != 0)
        unlink(tmp);
    return rc;
}

/* Remove what an earlier run left in DIR: results.json first (so that a
 * failure from here on never leaves one claiming success), then the other
 * outputs, so that a stream this run does not record is not mistaken for
 * one of its own.  Only the names this command writes are touched. */
static int remove_stale_outputs(run_ctx *c)
{
    static const char *const names[] = {
        "results.json", HC_RUN_CHECKPOINT_FILE, "spec.json", "series.csv",
        "ke_density.csv", "grain_velocities.csv", HC_RUN_ROWS_FILE,
        HC_RUN_CURVES_FILE, HC_RUN_PROGRESS_FILE};
    char path[PATH_LEN];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        if (join(path, c->out_dir, names[i]) != 0 ||
            (unlink(path) != 0 && errno != ENOENT)) {
            note_io_error(c, path);
            return -1;
        }
    }
    char dir[PATH_LEN];
    if (join(dir, c->out_dir, "curves") != 0) {
        note_io_error(c, c->out_dir);
        return -1;
    }
    DIR *d = opendir(dir);
    if (!d)
        return errno == ENOENT ? 0 : (note_io_error(c, dir), -1);
    struct dirent *e;
    int rc = 0;
    while ((e = readdir(d))) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".csv") != 0)
            continue;
        if (join(path, dir, e->d_name) != 0 ||
            (unlink(path) != 0 && errno != ENOENT)) {
            note_io_error(c, path);
            rc = -1;
            break;
        }
    }
    closedir(d);
    return rc;
}

/* A curve name as a file name: letters, digits, '_', '-', '.' kept. */
static void curve_file_name(char *out, size_t len, const char *name)
{
    size_t n = 0;
    for (const char *p = name; *p && n + 5 < len; p++) {
        char ch = *p;
        bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                  (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' ||
                  (ch == '.' && n > 0);
        out[n++] = ok ? ch : '_';
    }
    snprintf(out + n, len - n, ".csv");
}

/* DIR/curves/<name>.csv for every curve of the analyses. */
static int write_curves(run_ctx *c, const hc_analysis_results *r)
{
    size_t count = hc_analysis_curve_count(r);
    if (count == 0)
        return 0;
    char dir[PATH_LEN];
    join(dir, c->out_dir, "curves");
    if (make_dirs(dir) != 0) {
        note_io_error(c, dir);
        return -1;
    }
    for (size_t k = 0; k < count; k++) {
        const hc_curve *cv = hc_analysis_curve(r, k);
        char file[256], path[PATH_LEN];
        curve_file_name(file, sizeof file, cv->name ? cv->name : "curve");
        if (join(path, dir, file) != 0) {
            note_io_error(c, dir);
            return -1;
        }
        FILE *f = fopen(path, "w");
        if (!f) {
            note_io_error(c, path);
            return -1;
        }
        int bad = write_header(f, cv->columns, cv->ncols);
        for (size_t i = 0; !bad && i < cv->nrows; i++) {
            for (size_t j = 0; !bad && j < cv->ncols; j++)
                bad = fprintf(f, "%s%.17g", j ? "," : "",
                              cv->data[i * cv->ncols + j]) < 0;
            if (!bad)
                bad = fputc('\n', f) == EOF;
        }
        if (ferror(f))
            bad = 1;
        if (fclose(f) != 0 || bad) {
            note_io_error(c, path);
            return -1;
        }
    }
    return 0;
}

/* Reopen the tracked files of a checkpoint, cut back to the lengths it
 * recorded, positioned at their end.  0, or -1 (then the caller starts
 * over; nothing but these files was touched). */
static int reopen_tracked(run_ctx *c, const hc_sim *sim,
                          const hc_run_checkpoint *ck)
{
    const hc_record_plan *plan = hc_sim_plan(sim);
    bool want[HC_RUN_TRACKED_FILES] = {
        c->import_files, plan->series_every_us > 0,
        plan->ke_density_every_us > 0,
        plan->n_grains > 0 && plan->grains_every_us > 0};
    FILE **slots[HC_RUN_TRACKED_FILES] = {&c->rows, &c->series,
                                          &c->ke_density,
                                          &c->grain_velocities};
    for (int i = 0; i < HC_RUN_TRACKED_FILES; i++) {
        if (want[i] != (ck->lengths[i] >= 0))
            return -1;
        if (!want[i])
            continue;
        char path[PATH_LEN];
        if (join(path, c->out_dir, hc_run_tracked_files[i]) != 0)
            return -1;
        FILE *f = fopen(path, "r+b");
        struct stat st;
        if (!f)
            return -1;
        if (fstat(fileno(f), &st) != 0 || st.st_size < ck->lengths[i] ||
            ftruncate(fileno(f), (off_t)ck->lengths[i]) != 0 ||
            fseeko(f, 0, SEEK_END) != 0) {
            fclose(f);
            return -1;
        }
        setvbuf(f, NULL, _IOFBF, 1u << 20);
        *slots[i] = f;
    }
    return 0;
}

/* Close the tracked files opened so far (a resume that did not work). */
static void close_tracked(run_ctx *c)
{
    FILE **slots[HC_RUN_TRACKED_FILES] = {&c->rows, &c->series,
                                          &c->ke_density,
                                          &c->grain_velocities};
    for (int i = 0; i < HC_RUN_TRACKED_FILES; i++)
        if (*slots[i]) {
            fclose(*slots[i]);
            *slots[i] = NULL;
        }
}

/* DIR/curves.json: {name: curve} with each curve as the daemon stores it
 * (hc_curve_to_json). */
static int write_curves_json(run_ctx *c, const hc_analysis_results *r)
{
    json_t *doc = json_object();
    size_t count = r ? hc_analysis_curve_count(r) : 0;
    for (size_t k = 0; doc && k < count; k++) {
        const hc_curve *cv = hc_analysis_curve(r, k);
        json_t *cj = hc_curve_to_json(cv);
        if (!cj || json_object_set_new(doc, cv->name ? cv->name : "", cj)) {
            json_decref(doc);
            doc = NULL;
        }
    }
    if (!doc) {
        errno = ENOMEM;
        note_io_error(c, HC_RUN_CURVES_FILE);
        return -1;
    }
    int rc = write_json_atomic(c, HC_RUN_CURVES_FILE, doc);
    json_decref(doc);
    return rc;
}

/* Usage of `run`, to out. */
static void run_usage(FILE *out)
{
    fprintf(out, "usage: hertzchaind run SPEC.json|- --out DIR [--quiet] "
                 "[--checkpoint-every S] [--import-files] [--replica R]\n"
                 "  SPEC.json  a v1 job spec (schema/job-spec-v1.schema.json)"
                 "; - reads stdin\n"
                 "  --out DIR  where results.json and the CSV streams go "
                 "(created if missing)\n"
                 "  --quiet    no progress or summary, only errors\n"
                 "  --checkpoint-every S  keep DIR/checkpoint.bin, renewed "
                 "every S wall seconds;\n"
                 "             run again on DIR, the run resumes from it "
                 "(bit-identical outputs)\n"
                 "  --import-files  also DIR/rows.bin, DIR/curves.json and "
                 "DIR/progress.json\n"
                 "             (about once a second), which the daemon's "
                 "Slurm executor imports\n"
                 "  --replica R  of an ensemble spec (\"ensemble\"), run "
                 "replica R alone (0 = the spec itself); the daemon runs "
                 "all of them in parallel\n");
}

/* Report an I/O error noted in c and return the I/O exit code. */
static int io_failure(run_ctx *c)
{
    end_progress_line(c);
    fprintf(stderr, "hertzchaind: cannot write %s: %s\n",
            c->io_path[0] ? c->io_path : c->out_dir,
            strerror(c->io_errno ? c->io_errno : EIO));
    return HC_EXIT_IO;
}

/* `hertzchaind run`: parse the arguments and the spec (nothing touches DIR
 * before both are valid), run, write the outputs; returns the exit code. */
int hc_cmd_run(int argc, char **argv)
{
    const char *spec_path = NULL, *out_dir = NULL, *replica_arg = NULL;
    bool quiet = false, import_files = false;
    double checkpoint_every_s = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--checkpoint-every") == 0) {
            char *end = NULL;
            double v = i + 1 < argc ? strtod(argv[i + 1], &end) : 0;
            if (i + 1 >= argc || end == argv[i + 1] || *end || !(v > 0) ||
                v > 1e6) {
                fprintf(stderr, "hertzchaind: run: --checkpoint-every needs "
                                "seconds in (0, 1e6], got %s\n",
                        i + 1 < argc ? argv[i + 1] : "nothing");
                return HC_EXIT_USAGE;
            }
            checkpoint_every_s = v;
            i++;
            continue;
        }
        if (strcmp(a, "--import-files") == 0) {
            import_files = true;
            continue;
        }
        if (strcmp(a, "--out") == 0 || strcmp(a, "-o") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "hertzchaind: run: --out needs a directory\n");
                return HC_EXIT_USAGE;
            }
            out_dir = argv[++i];
        } else if (strncmp(a, "--out=", 6) == 0) {
            out_dir = a + 6;
        } else if (strcmp(a, "--replica") == 0 && i + 1 < argc) {
            replica_arg = argv[++i];
        } else if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) {
            quiet = true;
        } else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            run_usage(stdout);
            return HC_EXIT_OK;
        } else if (a[0] == '-' && a[1] != '\0') {
            fprintf(stderr, "hertzchaind: run: unknown option %s\n", a);
            run_usage(stderr);
            return HC_EXIT_USAGE;
        } else if (!spec_path) {
            spec_path = a;
        } else {
            fprintf(stderr, "hertzchaind: run: more than one spec (%s, %s)\n",
                    spec_path, a);
            return HC_EXIT_USAGE;
        }
    }
    if (!spec_path || !out_dir || !out_dir[0]) {
        fprintf(stderr, "hertzchaind: run: %s\n",
                !spec_path ? "no spec given" : "--out DIR is required");
        run_usage(stderr);
        return HC_EXIT_USAGE;
    }

    int status = HC_EXIT_JOB_FAILED;
    hc_error err;
    hc_error_clear(&err);
    run_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    ctx.out_dir = out_dir;
    ctx.quiet = quiet;
    ctx.tty = isatty(STDERR_FILENO) == 1;
    ctx.import_files = import_files;
    ctx.checkpoint_every_s = checkpoint_every_s;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ctx.cpu0);
    hc_spec *spec = NULL;
    hc_sim *sim = NULL;
    hc_analysis_results *analyses = NULL;
    json_t *results = NULL;
    char *text = NULL;
    size_t len = 0;

    /* 1. The spec: nothing is created in DIR unless it is valid. */
    if (!(text = read_all(spec_path, &len))) {
        fprintf(stderr, "hertzchaind: cannot read spec %s: %s\n", spec_path,
                strerror(errno));
        status = HC_EXIT_USAGE;
        goto done;
    }
    if (!(spec = malloc(sizeof *spec))) {
        fprintf(stderr, "hertzchaind: out of memory\n");
        goto done;
    }
    if (hc_spec_from_text(text, len, spec, &err) != HC_OK) {
        fprintf(stderr, "hertzchaind: invalid spec: %s\n", err.message);
        status = HC_EXIT_USAGE;
        goto done;
    }
    /* An ensemble is the daemon's (its replicas in parallel, the aggregate);
     * here one trajectory is run, so which one must be said. */
    if (spec->ensemble.replicas > 1 || replica_arg) {
        char *end = NULL;
        long r = replica_arg ? strtol(replica_arg, &end, 10) : -1;
        if (!replica_arg || !*replica_arg || *end || r < 0 ||
            r >= spec->ensemble.replicas) {
            fprintf(stderr, "hertzchaind: run: %s%s%s: /ensemble/replicas is "
                    "%d; give --replica R (0 … %d) to run one replica here, "
                    "or submit the spec to the daemon (POST /v1/jobs), which "
                    "runs every replica and their statistics\n",
                    replica_arg ? "--replica " : "the spec is an ensemble",
                    replica_arg ? replica_arg : "",
                    replica_arg ? " is not a replica of this spec" : "",
                    spec->ensemble.replicas, spec->ensemble.replicas - 1);
            status = HC_EXIT_USAGE;
            goto done;
        }
        if (hc_spec_replica(spec, spec->ensemble.mode, (int)r,
                            spec->ensemble.perturbation, spec, &err) != HC_OK) {
            fprintf(stderr, "hertzchaind: invalid spec: %s\n", err.message);
            status = HC_EXIT_USAGE;
            goto done;
        }
    }

    /* 2. The record plan (widened by what the analyses need) and the run. */
    hc_record_plan plan;
    if (hc_record_plan_from_spec(spec, &plan, &err) == HC_OK) {
        hc_analysis_extend_plan(spec, &plan);
        sim = hc_sim_new(spec, &plan, &err);
    }
    if (!sim) {
        fprintf(stderr, "hertzchaind: %s%s\n",
                err.code == HC_EINVAL ? "invalid spec: " : "", err.message);
        status = err.code == HC_EINVAL ? HC_EXIT_USAGE : HC_EXIT_JOB_FAILED;
        goto done;
    }
    /* The daemon's pool always runs the collector (its results.json has
     * the analyses' section even when none is selected): a run for the
     * daemon, or one that checkpoints (the collector is in the blob), does
     * the same. */
    bool daemon_like = import_files || checkpoint_every_s > 0;
    if ((daemon_like || hc_analysis_selected(spec) != 0) &&
        !(ctx.collector = hc_collector_new(spec, hc_sim_system(sim),
                                           hc_sim_plan(sim), &err))) {
        fprintf(stderr, "hertzchaind: %s\n", err.message);
        goto done;
    }
    ctx.spec = spec;
    ctx.series_stored = hc_sim_summary(sim)->series_every_us > 0;
    hc_spec_canonical_hash(spec, ctx.spec_hash);
    hc_series_envelope_init(&ctx.env);

    /* 3. DIR: a checkpoint of this spec resumes the run; otherwise stale
     * outputs go first, then the streams open. */
    if (make_dirs(out_dir) != 0) {
        note_io_error(&ctx, out_dir);
        status = io_failure(&ctx);
        goto done;
    }
    bool resumed = false;
    if (checkpoint_every_s > 0) {
        hc_run_checkpoint ck;
        hc_error cerr;
        int crc = hc_run_checkpoint_read(out_dir, &ck, &cerr);
        if (crc == HC_OK && strcmp(ck.spec_hash, ctx.spec_hash) == 0 &&
            hc_job_checkpoint_load(sim, ctx.collector, &ctx.env, ck.blob,
                                   ck.blob_size, &cerr) == HC_OK &&
            reopen_tracked(&ctx, sim, &ck) == 0) {
            resumed = true;
            if (!quiet)
                fprintf(stderr, "hertzchaind: resuming from %s/%s at step "
                        "%lld\n", out_dir, HC_RUN_CHECKPOINT_FILE,
                        (long long)ck.step);
        } else if (crc != HC_STORE_ENOTFOUND) {
            if (!quiet)
                fprintf(stderr, "hertzchaind: %s/%s not used (%s); running "
                        "from the start\n", out_dir, HC_RUN_CHECKPOINT_FILE,
                        crc != HC_OK ? cerr.message
                        : strcmp(ck.spec_hash, ctx.spec_hash) != 0
                            ? "another spec's"
                            : "it does not fit this run");
            close_tracked(&ctx);
            /* Half-loaded: start from fresh ones. */
            hc_collector_free(ctx.collector);
            hc_sim_free(sim);
            hc_series_envelope_init(&ctx.env);
            ctx.collector = NULL;
            if (!(sim = hc_sim_new(spec, &plan, &err)) ||
                !(ctx.collector = hc_collector_new(spec, hc_sim_system(sim),
                                                   hc_sim_plan(sim), &err))) {
                free(ck.blob_owned);
                fprintf(stderr, "hertzchaind: %s\n", err.message);
                goto done;
            }
        }
        free(ck.blob_owned);
    }
    if (!resumed) {
        if (remove_stale_outputs(&ctx) != 0) {
            status = io_failure(&ctx);
            goto done;
        }
        json_t *canonical = hc_spec_to_json(spec);
        int wrote =
            canonical ? write_json_atomic(&ctx, "spec.json", canonical) : -1;
        json_decref(canonical);
        if (wrote != 0 || open_streams(&ctx, sim) != 0) {
            status = io_failure(&ctx);
            goto done;
        }
    }
    ctx.last_checkpoint_s = hc__now_monotonic();

    ctx.sim = sim;
    hc_sink sink = {
        .ctx = &ctx,
        .series = sink_series,
        .vector = sink_vector,
        .progress = sink_progress,
        .progress_every_steps = 0,
    };
    int rc = hc_sim_run(sim, &sink, &err);
    end_progress_line(&ctx);
    close_out(&ctx, &ctx.series, "series.csv");
    close_out(&ctx, &ctx.ke_density, "ke_density.csv");
    close_out(&ctx, &ctx.grain_velocities, "grain_velocities.csv");
    close_out(&ctx, &ctx.rows, HC_RUN_ROWS_FILE);
    if (ctx.io_errno) {
        status = io_failure(&ctx);
        goto done;
    }
    if (rc != HC_OK) {
        fprintf(stderr, "hertzchaind: run failed: %s\n", err.message);
        status = HC_EXIT_JOB_FAILED;
        goto done;
    }
    const hc_run_summary *sum = hc_sim_summary(sim);

    /* 4. Analyses, from what the collector kept. */
    if (ctx.collector) {
        if (hc_analysis_run(ctx.collector, sum, &analyses, &err) != HC_OK) {
            fprintf(stderr, "hertzchaind: analyses failed: %s\n", err.message);
            status = HC_EXIT_JOB_FAILED;
            goto done;
        }
        if (write_curves(&ctx, analyses) != 0) {
            status = io_failure(&ctx);
            goto done;
        }
    }
    if (import_files && write_curves_json(&ctx, analyses) != 0) {
        status = io_failure(&ctx);
        goto done;
    }

    /* 5. results.json last: its presence means success. */
    if (!(results = hc_results_to_json(spec, hc_sim_system(sim), sum,
                                       analyses))) {
        fprintf(stderr, "hertzchaind: could not build results.json (out of "
                        "memory)\n");
        goto done;
    }
    if (write_json_atomic(&ctx, "results.json", results) != 0) {
        status = io_failure(&ctx);
        goto done;
    }
    /* Done: a run started again on DIR starts over, never from a
     * checkpoint older than its results. */
    char ck_path[PATH_LEN];
    if (join(ck_path, out_dir, HC_RUN_CHECKPOINT_FILE) == 0)
        unlink(ck_path);
    char results_path[PATH_LEN];
    if (!quiet && join(results_path, out_dir, "results.json") == 0)
        printf("%s: n = %d, dt = %.6g us, %lld steps to t = %.6g us in "
               "%.3g s (%.3g ns per grain-step); energy error max %.3g, "
               "final %.3g; results in %s\n",
               spec->name[0] ? spec->name : spec_path, spec->n, sum->dt_us,
               (long long)sum->steps, sum->t_end_us, sum->wall_seconds,
               sum->ns_per_grain_step, sum->max_rel_error,
               sum->final_rel_error, results_path);
    status = HC_EXIT_OK;

done:
    /* Streams still open here belong to a run that did not finish. */
    if (ctx.series)
        fclose(ctx.series);
    if (ctx.ke_density)
        fclose(ctx.ke_density);
    if (ctx.grain_velocities)
        fclose(ctx.grain_velocities);
    if (ctx.rows)
        fclose(ctx.rows);
    hc_job_checkpoint_free(&ctx.ckpt);
    json_decref(results);
    hc_analysis_results_free(analyses);
    hc_collector_free(ctx.collector);
    hc_sim_free(sim);
    free(spec);
    free(text);
    return status;
}
