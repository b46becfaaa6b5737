/* The one pool of forked worker processes of the program: the sweep's local
 * workers and the points of a flow curve that start from the prepared state
 * (cli/pool.h). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>
#include "cli.h"
#include "pool.h"
#include "vmrheo/flowcurve.h" /* enum vmr_point_state */

int vmr_cli_fork_pool(int n, int *state, int workers, int interrupted_state, volatile sig_atomic_t *stop,
                      int (*run)(int i, void *user), void (*event)(int i, int code, void *user), void *user)
{
    pid_t *pid = calloc((size_t)(n > 0 ? n : 1), sizeof *pid);
    if (!pid) {
        vmr_cli_error("out of memory");
        return -1;
    }
    int running = 0, next = 0, failed = 0, rc = 0;
    for (;;) {
        while (!*stop && running < workers && next < n) {
            if (state[next] != VMR_POINT_PENDING) {
                next++;
                continue;
            }
            fflush(NULL);
            pid_t p = fork();
            if (p < 0) {
                vmr_cli_error("cannot start a worker: %s", strerror(errno));
                rc = -1;
                break;
            }
            if (p == 0)
                _exit(run(next, user));
            pid[next] = p;
            state[next] = VMR_POINT_RUNNING;
            running++;
            if (event)
                event(next, -1, user);
            next++;
        }
        if (running == 0 || rc < 0)
            break;
        int wst;
        pid_t p = waitpid(-1, &wst, 0);
        if (p < 0) {
            if (errno == EINTR) {
                /* a signal: the running workers checkpoint and stop too */
                if (*stop)
                    for (int i = 0; i < n; i++)
                        if (state[i] == VMR_POINT_RUNNING)
                            kill(pid[i], SIGTERM);
                continue;
            }
            break;
        }
        for (int i = 0; i < n; i++)
            if (state[i] == VMR_POINT_RUNNING && pid[i] == p) {
                int code = WIFEXITED(wst) ? WEXITSTATUS(wst) : 128 + (WIFSIGNALED(wst) ? WTERMSIG(wst) : 0);
                state[i] = code == 0                      ? VMR_POINT_DONE
                           : code == VMR_EXIT_INTERRUPTED ? interrupted_state
                                                          : VMR_POINT_FAILED;
                failed += code != 0 && code != VMR_EXIT_INTERRUPTED;
                running--;
                if (event)
                    event(i, code, user);
                break;
            }
    }
    /* a worker that could not start leaves the others to finish */
    while (running > 0) {
        int wst;
        pid_t p = waitpid(-1, &wst, 0);
        if (p < 0 && errno != EINTR)
            break;
        for (int i = 0; p > 0 && i < n; i++)
            if (state[i] == VMR_POINT_RUNNING && pid[i] == p) {
                state[i] = WIFEXITED(wst) && WEXITSTATUS(wst) == 0 ? VMR_POINT_DONE : VMR_POINT_FAILED;
                running--;
                if (event)
                    event(i, WIFEXITED(wst) ? WEXITSTATUS(wst) : 1, user);
            }
    }
    free(pid);
    return rc < 0 ? -1 : failed;
}
