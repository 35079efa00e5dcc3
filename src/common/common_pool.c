/* SPDX-License-Identifier: MIT */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "lumx_internal.h"

struct lumx_pool {
    pthread_mutex_t mu;
    pthread_cond_t work; /* a job was queued, or shutdown */
    pthread_cond_t done; /* a job finished */
    lumx_job *head, *tail;
    int stop;
    unsigned nworkers;
    pthread_t *threads;
};

static void run_job(lumx_job *j)
{
    lumx_errclear();
    j->rc = j->fn(j->arg);
    if (j->rc < 0)
        snprintf(j->msg, sizeof j->msg, "%s", lumx_errmsg());
}

static void *worker(void *arg)
{
    lumx_pool *p = arg;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->head && !p->stop)
            pthread_cond_wait(&p->work, &p->mu);
        if (!p->head)
            break;
        lumx_job *j = p->head;
        p->head = j->next;
        if (!p->head)
            p->tail = NULL;
        pthread_mutex_unlock(&p->mu);
        run_job(j);
        pthread_mutex_lock(&p->mu);
        j->done = 1;
        pthread_cond_broadcast(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

int lumx_pool_new(lumx_pool **out, unsigned workers)
{
    lumx_pool *p = lumx_calloc(1, sizeof *p);
    if (!p)
        return LUMX_ENOMEM;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->work, NULL);
    pthread_cond_init(&p->done, NULL);
    if (workers) {
        p->threads = lumx_calloc(workers, sizeof *p->threads);
        if (!p->threads) {
            lumx_pool_free(p);
            return LUMX_ENOMEM;
        }
        for (unsigned i = 0; i < workers; i++) {
            if (pthread_create(&p->threads[i], NULL, worker, p) != 0) {
                lumx_pool_free(p);
                return lumx_fail(LUMX_ENOMEM, "cannot start worker thread");
            }
            p->nworkers++;
        }
    }
    *out = p;
    return 0;
}

void lumx_pool_free(lumx_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->mu);
    p->stop = 1;
    pthread_cond_broadcast(&p->work);
    pthread_mutex_unlock(&p->mu);
    for (unsigned i = 0; i < p->nworkers; i++)
        pthread_join(p->threads[i], NULL);
    free(p->threads);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->work);
    pthread_cond_destroy(&p->done);
    free(p);
}

unsigned lumx_pool_workers(const lumx_pool *p) { return p ? p->nworkers : 0; }

void lumx_pool_submit(lumx_pool *p, lumx_job *j, int (*fn)(void *), void *arg)
{
    j->fn = fn;
    j->arg = arg;
    j->rc = 0;
    j->done = 0;
    j->msg[0] = 0;
    j->next = NULL;
    if (!p || !p->nworkers) {
        run_job(j);
        j->done = 1;
        return;
    }
    pthread_mutex_lock(&p->mu);
    if (p->tail)
        p->tail->next = j;
    else
        p->head = j;
    p->tail = j;
    pthread_cond_signal(&p->work);
    pthread_mutex_unlock(&p->mu);
}

int lumx_pool_wait(lumx_pool *p, lumx_job *j)
{
    if (p && p->nworkers) {
        pthread_mutex_lock(&p->mu);
        while (!j->done)
            pthread_cond_wait(&p->done, &p->mu);
        pthread_mutex_unlock(&p->mu);
    }
    if (j->rc < 0)
        lumx_fail(j->rc, "%s", j->msg);
    return j->rc;
}

/* lumx_pool_for: workers and the caller take indices from a shared counter.
 * The reported error is the one with the smallest index, so the message does
 * not depend on scheduling. */
typedef struct pfor {
    int (*fn)(void *, size_t);
    void *arg;
    size_t n;
    _Atomic size_t next;
    pthread_mutex_t mu;
    size_t err_i;
    int err_rc;
    char err_msg[512];
} pfor;

static int pfor_run(void *arg)
{
    pfor *f = arg;
    for (;;) {
        size_t i = atomic_fetch_add(&f->next, 1);
        if (i >= f->n)
            break;
        lumx_errclear();
        int rc = f->fn(f->arg, i);
        if (rc < 0) {
            pthread_mutex_lock(&f->mu);
            if (i < f->err_i) {
                f->err_i = i;
                f->err_rc = rc;
                snprintf(f->err_msg, sizeof f->err_msg, "%s", lumx_errmsg());
            }
            pthread_mutex_unlock(&f->mu);
            /* stop handing out further indices */
            atomic_store(&f->next, f->n);
        }
    }
    return 0;
}

int lumx_pool_for(lumx_pool *p, size_t n, int (*fn)(void *, size_t), void *arg)
{
    pfor f = {.fn = fn, .arg = arg, .n = n, .err_i = SIZE_MAX, .err_rc = 0};
    atomic_init(&f.next, 0);
    pthread_mutex_init(&f.mu, NULL);
    unsigned nw = p ? p->nworkers : 0;
    if (nw > n)
        nw = n ? (unsigned)n - 1 : 0;
    lumx_job *jobs = NULL;
    if (nw) {
        jobs = lumx_calloc(nw, sizeof *jobs);
        if (!jobs)
            nw = 0;
    }
    for (unsigned w = 0; w < nw; w++)
        lumx_pool_submit(p, &jobs[w], pfor_run, &f);
    pfor_run(&f);
    for (unsigned w = 0; w < nw; w++)
        lumx_pool_wait(p, &jobs[w]);
    free(jobs);
    pthread_mutex_destroy(&f.mu);
    if (f.err_rc < 0)
        return lumx_fail(f.err_rc, "%s", f.err_msg);
    return 0;
}

unsigned lumx_ncpu(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (unsigned)n : 1;
}

uint64_t lumx_physmem(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), psz = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || psz <= 0)
        return 0;
    return (uint64_t)pages * (uint64_t)psz;
}
