/* hertzchain — running one Slurm client command (sbatch, squeue, scancel)
 * for the Slurm executor.
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * posix_spawnp with an argument vector: no shell ever parses anything, so
 * no byte of any argument is interpreted (and the executor never puts a
 * byte of a job's spec on a command line anyway: the spec is a file in the
 * spool directory).  The child gets the daemon's environment (SLURM_CONF
 * among it), stdin from /dev/null, an empty signal mask (the daemon blocks
 * SIGINT/SIGTERM in every thread for its sigwait; a child must not inherit
 * that) and default dispositions.  Its stdout and stderr are read through
 * pipes into buffers with hard maxima; a command that outlives its timeout
 * is killed (SIGKILL) and reaped, so no call can hang the executor.
 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/clock.h"
#include "jobs/slurm.h"

extern char **environ;

void hc__slurm_out_clear(hc__slurm_out *o)
{
    hc__textbuf_finish(&o->out);
    hc__textbuf_finish(&o->err);
}

int hc__slurm_run(const char *const *argv, double timeout_s,
                  size_t max_out, hc__slurm_out *o, hc_error *err)
{
    memset(o, 0, sizeof *o);
    hc__textbuf_init(&o->out, max_out);
    hc__textbuf_init(&o->err, 64 * 1024);
    o->exit_status = -1;
    double t0 = hc__now_monotonic();
    int po[2] = {-1, -1}, pe[2] = {-1, -1};
    /* Close-on-exec (only this thread spawns, so no other child can
     * inherit them between pipe and fcntl). */
    if (pipe(po) != 0 || pipe(pe) != 0 ||
        fcntl(po[0], F_SETFD, FD_CLOEXEC) || fcntl(po[1], F_SETFD, FD_CLOEXEC)
        || fcntl(pe[0], F_SETFD, FD_CLOEXEC) ||
        fcntl(pe[1], F_SETFD, FD_CLOEXEC)) {
        int e = errno;
        for (int k = 0; k < 2; k++) {
            if (po[k] >= 0)
                close(po[k]);
            if (pe[k] >= 0)
                close(pe[k]);
        }
        return hc_error_set(err, HC_EIO, NULL, "%s: cannot make a pipe: %s",
                            argv[0], strerror(e));
    }
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t at;
    posix_spawn_file_actions_init(&fa);
    posix_spawnattr_init(&at);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, po[1], 1);
    posix_spawn_file_actions_adddup2(&fa, pe[1], 2);
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    posix_spawnattr_setsigmask(&at, &none);
    posix_spawnattr_setsigdefault(&at, &all);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGMASK |
                                      POSIX_SPAWN_SETSIGDEF);
    pid_t pid;
    /* posix_spawnp's argv is char *const[] for historical reasons; the
     * strings are not modified. */
    char *const *args;
    memcpy(&args, &argv, sizeof args);
    int src = posix_spawnp(&pid, argv[0], &fa, &at, args, environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    close(po[1]);
    close(pe[1]);
    if (src != 0) {
        close(po[0]);
        close(pe[0]);
        return hc_error_set(err, HC_EIO, NULL, "cannot run %s: %s", argv[0],
                            strerror(src));
    }
    struct pollfd fds[2] = {{po[0], POLLIN, 0}, {pe[0], POLLIN, 0}};
    hc__textbuf *bufs[2] = {&o->out, &o->err};
    int open_fds = 2;
    bool timed_out = false;
    while (open_fds > 0) {
        double left = timeout_s - (hc__now_monotonic() - t0);
        if (left <= 0) {
            timed_out = true;
            break;
        }
        int pr = poll(fds, 2, (int)(left * 1000) + 1);
        if (pr < 0 && errno == EINTR)
            continue;
        if (pr < 0)
            break;
        for (int k = 0; k < 2; k++) {
            if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP |
                                                      POLLERR)))
                continue;
            char chunk[8192];
            ssize_t got = read(fds[k].fd, chunk, sizeof chunk);
            if (got > 0) {
                /* Past the maximum the rest is read and dropped: the
                 * child must not block on a full pipe. */
                if (!bufs[k]->failed)
                    hc__textbuf_append(bufs[k], chunk, (size_t)got);
                continue;
            }
            if (got < 0 && errno == EINTR)
                continue;
            close(fds[k].fd);
            fds[k].fd = -1;
            open_fds--;
        }
    }
    for (int k = 0; k < 2; k++)
        if (fds[k].fd >= 0)
            close(fds[k].fd);
    if (timed_out)
        kill(pid, SIGKILL);
    int wst = 0;
    while (waitpid(pid, &wst, 0) < 0 && errno == EINTR)
        ;
    o->duration_s = hc__now_monotonic() - t0;
    if (!o->out.data)
        hc__textbuf_puts(&o->out, "");
    if (!o->err.data)
        hc__textbuf_puts(&o->err, "");
    if (timed_out)
        return hc_error_set(err, HC_EIO, NULL,
                            "%s did not answer within %.0f s (killed)",
                            argv[0], timeout_s);
    if (o->out.over_max)
        return hc_error_set(err, HC_EIO, NULL,
                            "%s printed more than %zu bytes", argv[0],
                            max_out);
    o->exit_status = WIFEXITED(wst) ? WEXITSTATUS(wst)
                                    : 128 + (WIFSIGNALED(wst) ? WTERMSIG(wst)
                                                              : 0);
    return HC_OK;
}
