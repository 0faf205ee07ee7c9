/* hertzchain — the options of `hertzchaind serve` (see serve_options.h).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * The table below is the only list of serve's options.  Error messages
 * name the flag ("--workers: '0' is not a number in (0, 1024]") or the
 * file, line and key ("serve.conf:3: workers: ..."), with the parser's
 * reason in both.
 */
#include "serve_options.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/exit_codes.h"
#include "common/roff.h"
#include "hc_config.h"

/* ------------------------------------------------------------------ */
/* Parsers                                                             */

/* A number in (0, o->max]. */
static bool parse_positive(const hc__serve_option *o, const char *v,
                           void *field, char *why, size_t len)
{
    char *end = NULL;
    errno = 0;
    double x = strtod(v, &end);
    if (v[0] == '\0' || *end != '\0' || errno == ERANGE || !(x > 0) ||
        x > o->max) {
        snprintf(why, len, "'%s' is not a number in (0, %g]", v, o->max);
        return false;
    }
    *(double *)field = x;
    return true;
}

/* A whole number in [1, o->max]. */
static bool parse_whole(const hc__serve_option *o, const char *v,
                        void *field, char *why, size_t len)
{
    double x;
    if (!parse_positive(o, v, &x, why, len))
        return false;
    if (x != floor(x)) {
        snprintf(why, len, "'%s' is not a whole number", v);
        return false;
    }
    *(double *)field = x;
    return true;
}

/* Any non-empty text (a path, an address: checked where it is used). */
static bool parse_text(const hc__serve_option *o, const char *v, void *field,
                       char *why, size_t len)
{
    (void)o;
    if (v[0] == '\0') {
        snprintf(why, len, "needs a value");
        return false;
    }
    *(const char **)field = v;
    return true;
}

/* A switch: "true" when given as a flag; in the file true/false, yes/no,
 * on/off, 1/0. */
static bool parse_switch(const hc__serve_option *o, const char *v,
                         void *field, char *why, size_t len)
{
    (void)o;
    static const char *const yes[] = {"true", "yes", "on", "1"};
    static const char *const no[] = {"false", "no", "off", "0"};
    for (size_t i = 0; i < 4; i++) {
        if (strcmp(v, yes[i]) == 0) {
            *(bool *)field = true;
            return true;
        }
        if (strcmp(v, no[i]) == 0) {
            *(bool *)field = false;
            return true;
        }
    }
    snprintf(why, len, "'%s' is not true or false (also yes/no, on/off, "
                       "1/0)", v);
    return false;
}

/* One more value of a repeatable option (an hc__serve_list). */
static bool parse_append(const hc__serve_option *o, const char *v,
                         void *field, char *why, size_t len)
{
    hc__serve_list *l = field;
    if (!parse_text(o, v, &l->items[l->n < HC__SERVE_LIST_MAX ? l->n : 0],
                    why, len))
        return false;
    if (l->n == HC__SERVE_LIST_MAX) {
        snprintf(why, len, "at most %d", HC__SERVE_LIST_MAX);
        return false;
    }
    l->n++;
    return true;
}

/* local or slurm. */
static bool parse_executor(const hc__serve_option *o, const char *v,
                           void *field, char *why, size_t len)
{
    (void)o;
    if (strcmp(v, "local") != 0 && strcmp(v, "slurm") != 0) {
        snprintf(why, len, "'%s' is not local or slurm", v);
        return false;
    }
    *(bool *)field = strcmp(v, "slurm") == 0;
    return true;
}

/* A number of seconds in [0.1, o->max]. */
static bool parse_poll(const hc__serve_option *o, const char *v, void *field,
                       char *why, size_t len)
{
    double x;
    if (!parse_positive(o, v, &x, why, len) || x < 0.1) {
        snprintf(why, len, "at least 0.1");
        return false;
    }
    *(double *)field = x;
    return true;
}

/* ------------------------------------------------------------------ */
/* The table                                                           */

#define F(field) offsetof(hc__serve_args, field)
#define BOTH (HC__SERVE_FLAG | HC__SERVE_KEY)

const hc__serve_option hc__serve_options[] = {
    {"listen", "HOST:PORT", "127.0.0.1:8080", NULL,
     "address to listen on: a host name (resolved with getaddrinfo; the "
     "first of its addresses that binds is served), a numeric IPv4 address "
     "or [IPv6]:PORT; port 0 picks a free one; the URL is printed as "
     "\"listening on http://HOST:PORT\"",
     F(listen), parse_text, 0, BOTH},
    {"db", "PATH", NULL,
     "$STATE_DIRECTORY/hertzchain.db under systemd, else "
     "$XDG_DATA_HOME/hertzchain/hertzchain.db, else "
     "~/.local/share/hertzchain/hertzchain.db",
     "the SQLite database", F(db), parse_text, 0, BOTH},
    {"init", NULL, NULL, NULL,
     "make a new database at --db (missing or 0 bytes; never over an "
     "existing one); without it a missing --db is an error, while the "
     "default path is created on first use",
     F(init), parse_switch, 0, BOTH},
    {"workers", "N", NULL, "one per core", "simulation threads",
     F(workers), parse_whole, 1024, BOTH},
    {"web", "DIR", NULL, HC_INSTALL_WEB_DIR " (the installed daemon's own "
     "files; a binary run from the build tree serves the source tree's "
     "web/)", "static files served at /", F(web), parse_text, 0, BOTH},
    {"max-queued", "N", "1000", NULL,
     "queued jobs per user; more answer 429", F(max_queued), parse_whole,
     1e9, BOTH},
    {"max-job-size", "GRAIN_STEPS", "1e11", NULL,
     "grains x steps per job; more answer 413", F(max_job_size),
     parse_positive, 1e18, BOTH},
    {"checkpoint-every", "S", "5", NULL,
     "wall seconds between checkpoints of a running job",
     F(checkpoint_every_s), parse_positive, 3600, BOTH},
    {"max-job-storage-mb", "MB", "512", NULL,
     "predicted storage per job (MB = 2^20 bytes); more answer 413",
     F(max_job_storage_mb), parse_positive, 1e12, BOTH},
    {"storage-quota-gb", "GB", "10", NULL,
     "storage per user unless set with `user quota` (GB = 2^30 bytes)",
     F(storage_quota_gb), parse_positive, 1e9, BOTH},
    {"min-free-disk-mb", "MB", "1024", NULL,
     "free disk kept beside the database", F(min_free_disk_mb),
     parse_positive, 1e12, BOTH},
    {"max-connections", "N", "2048", NULL,
     "open connections at once (capped by the descriptor limit); more get "
     "503 at once", F(max_connections), parse_whole, 1e6, BOTH},
    {"max-connections-per-address", "N", "128", NULL,
     "of them from one client address; more are closed at once",
     F(max_per_address), parse_whole, 1e6, BOTH},
    {"header-timeout", "S", "10", NULL,
     "a request's headers must be complete S seconds after the connection "
     "opened or its previous reply", F(header_timeout_s), parse_positive,
     3600, BOTH},
    {"body-timeout", "S", "60", NULL,
     "and its body S seconds after the headers", F(body_timeout_s),
     parse_positive, 3600, BOTH},
    {"tls-cert", "FILE", NULL, NULL,
     "serve HTTPS with this PEM certificate (chain) and --tls-key (both or "
     "neither)", F(tls_cert), parse_text, 0, BOTH},
    {"tls-key", "FILE", NULL, NULL, "the PEM private key of --tls-cert",
     F(tls_key), parse_text, 0, BOTH},
    {"executor", "local|slurm", "local", NULL,
     "where jobs run: this machine's workers, or one Slurm batch job each "
     "(README \"Scaling out\")", F(slurm), parse_executor, 0, BOTH},
    {"slurm-spool", "DIR", NULL, NULL,
     "directory the compute nodes share (specs, outputs); --executor slurm",
     F(slurm_spool), parse_text, 0, BOTH},
    {"slurm-partition", "P", NULL, "the cluster's", "sbatch --partition",
     F(slurm_partition), parse_text, 0, BOTH},
    {"slurm-max-in-flight", "K", NULL, "256", "jobs handed to Slurm at once",
     F(slurm_max_in_flight), parse_whole, 100000, BOTH},
    {"slurm-poll-s", "S", NULL, "5", "least seconds between squeue calls",
     F(slurm_poll_s), parse_poll, 3600, BOTH},
    {"slurm-sbatch-arg", "ARG", NULL, NULL,
     "one more sbatch argument (repeatable; in the file one key per "
     "argument)", F(slurm_sbatch_args), parse_append, 0,
     BOTH | HC__SERVE_REPEAT},
    {"slurm-account-per-user", NULL, NULL, NULL,
     "sbatch --account=<hertzchain user>", F(slurm_account_per_user),
     parse_switch, 0, BOTH},
    {"metrics-public", NULL, NULL, NULL,
     "serve /metrics without a token (default: an admin's token)",
     F(metrics_public), parse_switch, 0, BOTH},
    {"example", NULL, NULL, NULL,
     "on a database without jobs, run the paper's steel-grain/rubber-wall "
     "chain and print where to see it", F(example), parse_switch, 0, BOTH},
    {"config", "FILE", NULL, NULL,
     "read options from FILE first: one `key = value` per line, the keys "
     "being the long options without their dashes (listen = "
     "127.0.0.1:8080); blank lines and lines starting with # are ignored; "
     "a flag given too overrides the file's key",
     F(config), parse_text, 0, HC__SERVE_FLAG},
    {"help", NULL, NULL, NULL, "this help (also -h)", F(help), parse_switch,
     0, HC__SERVE_FLAG},
};

#undef F
#undef BOTH

const size_t hc__serve_n_options =
    sizeof hc__serve_options / sizeof hc__serve_options[0];

const char hc__serve_notes[] =
    "On a new database an admin user is created.  On a terminal its token "
    "is printed once; otherwise (a service's journal, a log file) it is not "
    "printed, only written, mode 0600, and the file named.  The files: "
    "$XDG_CONFIG_HOME/hertzchain/tokens/HOST_PORT (else under ~/.config) and "
    ".../hertzchain/token when that does not exist yet, or, under systemd "
    "(StateDirectory=, $STATE_DIRECTORY set), only "
    "$STATE_DIRECTORY/admin-token; when none of them could be written and "
    "stdout is not a terminal, DB.admin-token beside the database.  An "
    "existing token file is never overwritten.\n"
    "\n"
    "A 0-byte or non-SQLite file is refused, and a database failing PRAGMA "
    "quick_check (bounded to 5 s) too (hertzchaind check --db PATH runs the "
    "full integrity_check).  Files are created 0600, folders 0700.\n"
    "\n"
    "SIGTERM or SIGINT: stop accepting, checkpoint running jobs, exit 0; the "
    "next start resumes them.\n";

/* ------------------------------------------------------------------ */
/* Parsing                                                             */

/* The row of a flag ("--name" or "--name=value") or key; NULL if none.
 * *value is set to the text after '=' for "--name=value". */
static const hc__serve_option *find_option(const char *name, size_t n,
                                           unsigned where)
{
    for (size_t i = 0; i < hc__serve_n_options; i++) {
        const hc__serve_option *o = &hc__serve_options[i];
        if ((o->where & where) && strlen(o->name) == n &&
            memcmp(o->name, name, n) == 0)
            return o;
    }
    return NULL;
}

bool hc__serve_args_init(hc__serve_args *a)
{
    memset(a, 0, sizeof *a);
    for (size_t i = 0; i < hc__serve_n_options; i++) {
        const hc__serve_option *o = &hc__serve_options[i];
        char why[256];
        if (o->value && !o->parse(o, o->value, (char *)a + o->offset, why,
                                  sizeof why)) {
            fprintf(stderr, "hertzchaind serve: the default of --%s: %s\n",
                    o->name, why);
            return false;
        }
    }
    return true;
}

void hc__serve_args_finish(hc__serve_args *a)
{
    free(a->config_text);
    a->config_text = NULL;
}

/* The text of the small file at path (NUL-terminated, caller frees), or
 * NULL with the error on stderr. */
static char *read_config(const char *path)
{
    FILE *f = fopen(path, "re");
    if (!f) {
        fprintf(stderr, "hertzchaind serve: --config %s: %s\n", path,
                strerror(errno));
        return NULL;
    }
    const size_t max = (size_t)1 << 20;
    char *buf = malloc(max + 1);
    size_t n = buf ? fread(buf, 1, max + 1, f) : 0;
    bool err = ferror(f) != 0;
    fclose(f);
    if (!buf || err || n > max) {
        fprintf(stderr, "hertzchaind serve: --config %s: %s\n", path,
                !buf ? "out of memory"
                : err ? "read error"
                      : "larger than 1 MiB: not a config file");
        free(buf);
        return NULL;
    }
    buf[n] = '\0';
    return buf;
}

/* s without its leading and trailing blanks (in place). */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' ||
                     s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

static bool parse_lines(const char *path, char *text, hc__serve_args *a,
                        unsigned *lines_of);

bool hc__serve_parse_config(const char *path, hc__serve_args *a)
{
    char *text = read_config(path);
    if (!text)
        return false;
    free(a->config_text);
    a->config_text = text;
    /* Which keys this file set, to refuse one given twice (the second
     * would silently win). */
    unsigned *lines_of = calloc(hc__serve_n_options, sizeof *lines_of);
    if (!lines_of) {
        fprintf(stderr, "hertzchaind serve: --config %s: out of memory\n",
                path);
        return false;
    }
    bool ok = parse_lines(path, text, a, lines_of);
    free(lines_of);
    return ok;
}

/* The lines of the config file text (modified in place); lines_of[k] the
 * line that set option k, 0 if none yet. */
static bool parse_lines(const char *path, char *text, hc__serve_args *a,
                        unsigned *lines_of)
{
    unsigned line = 0;
    for (char *p = text; *p;) {
        char *eol = strchr(p, '\n');
        char *next = eol ? eol + 1 : p + strlen(p);
        if (eol)
            *eol = '\0';
        line++;
        char *s = trim(p);
        p = next;
        if (*s == '\0' || *s == '#')
            continue;
        char *eq = strchr(s, '=');
        if (!eq) {
            fprintf(stderr, "hertzchaind serve: %s:%u: expected key = value, "
                            "got '%s'\n", path, line, s);
            return false;
        }
        *eq = '\0';
        char *key = trim(s), *value = trim(eq + 1);
        const hc__serve_option *o = find_option(key, strlen(key),
                                                HC__SERVE_KEY);
        if (!o) {
            fprintf(stderr, "hertzchaind serve: %s:%u: unknown key '%s' (the "
                            "keys are serve's long options without their "
                            "dashes: hertzchaind serve --help)\n",
                    path, line, key);
            return false;
        }
        size_t k = (size_t)(o - hc__serve_options);
        if (lines_of[k] && !(o->where & HC__SERVE_REPEAT)) {
            fprintf(stderr, "hertzchaind serve: %s:%u: key '%s' was already "
                            "set on line %u\n", path, line, key, lines_of[k]);
            return false;
        }
        lines_of[k] = line;
        char why[512];
        if (value[0] == '\0') {
            fprintf(stderr, "hertzchaind serve: %s:%u: %s: needs a value\n",
                    path, line, key);
            return false;
        }
        if (!o->parse(o, value, (char *)a + o->offset, why, sizeof why)) {
            fprintf(stderr, "hertzchaind serve: %s:%u: %s: %s\n", path, line,
                    key, why);
            return false;
        }
    }
    return true;
}

/* The value of --config in argv, or NULL (the last one wins, like every
 * flag). */
static const char *config_flag(int argc, char **argv)
{
    const char *path = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--config") == 0 && i + 1 < argc)
            path = argv[++i];
        else if (strncmp(argv[i], "--config=", 9) == 0)
            path = argv[i] + 9;
    }
    return path;
}

static int parse_flags(int argc, char **argv, hc__serve_args *a,
                       bool *flagged);

int hc__serve_parse(int argc, char **argv, hc__serve_args *a)
{
    if (!hc__serve_args_init(a))
        return HC_EXIT_USAGE;
    const char *config = config_flag(argc, argv);
    if (config && !hc__serve_parse_config(config, a))
        return HC_EXIT_USAGE;
    /* A repeatable flag replaces the file's values the first time it is
     * given (flags override the file, lists included). */
    bool *flagged = calloc(hc__serve_n_options, sizeof *flagged);
    if (!flagged) {
        fprintf(stderr, "hertzchaind serve: out of memory\n");
        return HC_EXIT_IO;
    }
    int rc = parse_flags(argc, argv, a, flagged);
    free(flagged);
    return rc;
}

/* The flags of argv into a (see hc__serve_parse). */
static int parse_flags(int argc, char **argv, hc__serve_args *a,
                       bool *flagged)
{
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "-h") == 0)
            arg = "--help";
        const hc__serve_option *o = NULL;
        const char *value = NULL;
        if (strncmp(arg, "--", 2) == 0) {
            const char *eq = strchr(arg + 2, '=');
            size_t n = eq ? (size_t)(eq - arg - 2) : strlen(arg + 2);
            o = find_option(arg + 2, n, HC__SERVE_FLAG);
            if (o && eq) {
                value = eq + 1;
                if (!o->arg)   /* a switch takes no "=value" */
                    o = NULL;
            }
        }
        if (!o) {
            fprintf(stderr, "hertzchaind serve: unknown argument '%s' (see "
                            "hertzchaind serve --help)\n",
                    argv[i]);
            return HC_EXIT_USAGE;
        }
        if (!o->arg) {
            value = "true";
        } else if (!value) {
            if (i + 1 >= argc) {
                fprintf(stderr, "hertzchaind serve: %s needs a value\n",
                        argv[i]);
                return HC_EXIT_USAGE;
            }
            value = argv[++i];
        }
        size_t k = (size_t)(o - hc__serve_options);
        if ((o->where & HC__SERVE_REPEAT) && !flagged[k])
            ((hc__serve_list *)((char *)a + o->offset))->n = 0;
        flagged[k] = true;
        char why[512];
        if (!o->parse(o, value, (char *)a + o->offset, why, sizeof why)) {
            fprintf(stderr, "hertzchaind serve: --%s: %s\n", o->name, why);
            return HC_EXIT_USAGE;
        }
        if (a->help) {
            hc__serve_help(stdout);
            return HC_EXIT_OK;
        }
    }
    return -1;
}

/* ------------------------------------------------------------------ */
/* Help and man page                                                   */

/* The default of o as help words it, or NULL. */
static const char *default_text(const hc__serve_option *o)
{
    return o->value ? o->value : o->shown;
}

/* Print s wrapped at width, continuation lines led by lead (NULL: indent
 * blanks) and going on at column indent; the first line starts at column
 * col (already printed). */
static void wrap_led(FILE *out, const char *s, int col, int indent,
                     int width, const char *lead)
{
    while (*s) {
        while (*s == ' ')
            s++;
        size_t w = strcspn(s, " ");
        if (col > indent && col + 1 + (int)w > width) {
            if (lead)
                fprintf(out, "\n%s", lead);
            else
                fprintf(out, "\n%*s", indent, "");
            col = indent;
        } else if (col > indent) {
            fputc(' ', out);
            col++;
        }
        fwrite(s, 1, w, out);
        col += (int)w;
        s += w;
    }
    fputc('\n', out);
}

/* wrap_led with blanks. */
static void wrap(FILE *out, const char *s, int col, int indent, int width)
{
    wrap_led(out, s, col, indent, width, NULL);
}

void hc__serve_help(FILE *out)
{
    /* The synopsis: every flag in table order, wrapped under "serve". */
    const int indent = 25;
    fputs("usage: hertzchaind serve", out);
    int col = 24;
    for (size_t i = 0; i < hc__serve_n_options; i++) {
        const hc__serve_option *o = &hc__serve_options[i];
        char item[128];
        snprintf(item, sizeof item, "[--%s%s%s]", o->name, o->arg ? " " : "",
                 o->arg ? o->arg : "");
        int w = (int)strlen(item);
        if (col + 1 + w > 79) {
            fprintf(out, "\n%*s", indent, "");
            col = indent;
        } else {
            fputc(' ', out);
            col++;
        }
        fputs(item, out);
        col += w;
    }
    fputs("\n\n", out);
    const int text_col = 23;
    for (size_t i = 0; i < hc__serve_n_options; i++) {
        const hc__serve_option *o = &hc__serve_options[i];
        char head[128];
        snprintf(head, sizeof head, "  --%s%s%s", o->name, o->arg ? " " : "",
                 o->arg ? o->arg : "");
        fputs(head, out);
        int c = (int)strlen(head);
        if (c + 1 > text_col) {
            fprintf(out, "\n%*s", text_col, "");
        } else {
            fprintf(out, "%*s", text_col - c, "");
        }
        char text[1024];
        const char *d = default_text(o);
        snprintf(text, sizeof text, "%s%s%s%s", o->help, d ? " (default " : "",
                 d ? d : "", d ? ")" : "");
        wrap(out, text, text_col, text_col, 79);
    }
    fputc('\n', out);
    /* The notes, paragraph by paragraph. */
    const char *p = hc__serve_notes;
    while (*p) {
        size_t n = strcspn(p, "\n");
        char para[2048];
        snprintf(para, sizeof para, "%.*s", (int)n, p);
        if (n > 0)
            wrap(out, para, 0, 0, 79);
        else
            fputc('\n', out);
        p += n;
        if (*p == '\n')
            p++;
    }
}

void hc__serve_man_options(FILE *out)
{
    for (size_t i = 0; i < hc__serve_n_options; i++) {
        const hc__serve_option *o = &hc__serve_options[i];
        fputs(".TP\n\\fB", out);
        hc__roff_text(out, "--");
        hc__roff_text(out, o->name);
        fputs("\\fR", out);
        if (o->arg) {
            fputs(" \\fI", out);
            hc__roff_text(out, o->arg);
            fputs("\\fR", out);
        }
        fputc('\n', out);
        hc__roff_text(out, o->help);
        const char *d = default_text(o);
        if (d) {
            fputs(" (default ", out);
            hc__roff_text(out, d);
            fputc(')', out);
        }
        if (o->where & HC__SERVE_KEY) {
            fputs("; config key \\fB", out);
            hc__roff_text(out, o->name);
            fputs("\\fR", out);
        }
        fputc('\n', out);
    }
}

/* Print s wrapped at width, every line led by prefix. */
static void wrap_lines(FILE *out, const char *s, const char *prefix,
                       int width)
{
    int indent = (int)strlen(prefix);
    fputs(prefix, out);
    wrap_led(out, s, indent, indent, width, prefix);
}

void hc__serve_config_template(FILE *out)
{
    fputs("# hertzchaind serve --config FILE: one `key = value` a line, the "
          "keys being\n"
          "# serve's long options without their dashes.  Generated from "
          "serve's option\n"
          "# table (hertzchaind help --config), every key commented out "
          "with its\n"
          "# default.  A flag on the command line overrides the key here.\n",
          out);
    for (size_t i = 0; i < hc__serve_n_options; i++) {
        const hc__serve_option *o = &hc__serve_options[i];
        if (!(o->where & HC__SERVE_KEY))
            continue;
        char text[1024];
        snprintf(text, sizeof text, "%s%s%s", o->help,
                 o->shown ? "; default " : "", o->shown ? o->shown : "");
        fputs("\n", out);
        wrap_lines(out, text, "# ", 78);
        fprintf(out, "#%s = %s\n", o->name,
                o->value ? o->value : o->arg ? o->arg : "false");
    }
}
