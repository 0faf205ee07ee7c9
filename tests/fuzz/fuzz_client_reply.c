/* libFuzzer target: the CLI's handling of a server reply — the status and
 * body as hc__http_reply_parse reads them, then every printer the commands
 * use on what came back (client/).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * Input: 2 bytes choosing the status (200..599), then the body.  A 2xx
 * body that is JSON is printed as a job (`show`), as results (`results`),
 * as a progress line and in readable form; any other reply fills the
 * failure, which is printed as main prints it.  Everything goes to a
 * memory stream, and the check is the requirement of issue 12: whatever the
 * server sends, no byte of what the CLI prints is a control character other
 * than the newlines it writes itself (no ESC, BEL, CR, DEL, C1 or bidi
 * control), and nothing is printed unescaped.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "client.h"
#include "http.h"
#include "progress.h"
#include "table.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Abort when out holds a byte a terminal would act on. */
static void check_printable(const char *out, size_t len)
{
    const unsigned char *p = (const unsigned char *)out;
    for (size_t i = 0; i < len; i++) {
        if ((p[i] < 0x20 && p[i] != '\n') || p[i] == 0x7F)
            abort();
        if (p[i] == 0xC2 && i + 1 < len && p[i + 1] >= 0x80 && p[i + 1] <= 0x9F)
            abort();
        if (p[i] == 0xE2 && i + 2 < len && p[i + 1] == 0x80 &&
            p[i + 2] >= 0xAA && p[i + 2] <= 0xAE)
            abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2 || size > 65536)
        return 0;
    long status = 200 + (long)(((unsigned)data[0] << 8 | data[1]) % 400);
    const char *body = (const char *)data + 2;
    size_t len = size - 2;
    char *out = NULL;
    size_t out_len = 0;
    FILE *f = open_memstream(&out, &out_len);
    if (!f)
        abort();
    hc__failure fail;
    memset(&fail, 0, sizeof fail);
    json_t *reply = NULL;
    int rc = hc__http_reply_parse("http://127.0.0.1:1", "GET", "/v1/jobs/1",
                                  status, body, len, &reply, &fail);
    if (rc == 0) {
        if (!reply || status >= 300)
            abort();
        /* Shapes the commands expect, and whatever else came. */
        json_t *job = json_is_object(json_object_get(reply, "job"))
                          ? json_object_get(reply, "job") : reply;
        json_t *results = json_object_get(reply, "results");
        hc__print_job(f, job, true, json_is_object(results) ? results : NULL);
        if (json_is_object(reply))
            hc__print_results_summary(f, 1, reply);
        char line[256];
        hc__progress_format(job, true, line, sizeof line);
        fputs(line, f);
        fputc('\n', f);
        hc__print_readable(f, reply, NULL, 2);
        /* A table as `list` builds one: raw member names and strings as
         * cells (the table escapes them), formatted scalars beside. */
        static const char *const head[] = {"KEY", "VALUE", "TEXT"};
        hc__table *t = hc__table_new(3, head);
        if (!t)
            abort();
        const char *k;
        json_t *v;
        if (json_is_object(reply)) {
            json_object_foreach(reply, k, v) {
                char buf[160];
                hc__fmt_scalar(v, buf, sizeof buf);
                const char *row[] = {k, buf, json_string_value(v)};
                if (hc__table_add(t, row) != 0)
                    abort();
            }
        }
        hc__table_print(t, f);
        hc__table_free(t);
        json_decref(reply);
    } else {
        if (reply || rc == HC__EXIT_OK || fail.message[0] == '\0')
            abort();
        hc__failure_print(&fail, f);
    }
    if (fclose(f) != 0)
        abort();
    check_printable(out, out_len);
    free(out);
    return 0;
}
