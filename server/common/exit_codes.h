/* hertzchain — the exit codes of both binaries, `hertzchaind` and
 * `hertzchain`, in one table.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A code means the same thing from either binary, so that a script treats
 * `hertzchaind run` and `hertzchain submit --wait` alike.  The client's
 * codes are the contract users script against (README.md, "Exit codes");
 * the daemon's follow them.  Columns: name, value, what it means from the
 * daemon, what it means from the client.  Header only: the client links
 * none of the daemon's libraries.
 */
#ifndef HC_COMMON_EXIT_CODES_H
#define HC_COMMON_EXIT_CODES_H

#define HC_EXIT_TABLE(X)                                                      \
    X(HC_EXIT_OK, 0, "success", "success")                                    \
    X(HC_EXIT_JOB_FAILED, 1,                                                  \
      "the run failed (energy guard, non-finite, analyses)",                     \
      "the job failed or was cancelled")                                      \
    X(HC_EXIT_USAGE, 2, "usage error or invalid spec",                        \
      "usage error, a spec the server rejects, an unknown id")                \
    X(HC_EXIT_IO, 3, "I/O or database error (or another daemon holds it)",    \
      "server or network error")                                              \
    X(HC_EXIT_AUTH, 4, "(not used)",                                          \
      "authentication: a missing or wrong token, or not allowed")

enum {
#define HC__EXIT_ENUM(name, value, daemon, client) name = value,
    HC_EXIT_TABLE(HC__EXIT_ENUM)
#undef HC__EXIT_ENUM
};

#endif
