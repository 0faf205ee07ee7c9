/* hertzchaind serve --example (see serve_example.c). */
#ifndef HC_SERVE_EXAMPLE_H
#define HC_SERVE_EXAMPLE_H

#include "jobs/jobs.h"
#include "store/store.h"

/* Submit the main example as the first admin when db holds no jobs, wait
 * for it and print its figures and its page under url.  HC_OK also when
 * the database already had jobs (nothing submitted). */
int hc__serve_example(hc_pool *pool, hc_store *db, const char *url);

#endif
