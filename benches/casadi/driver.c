/* The CasADi side of the comparison (benches/casadi/compare.sh): loads the shared library that
 * CasADi's code generator wrote for the ESTM (functions `rhs` and `jacobian`, each
 * f(x[8], u[1], p[60]) -> dense output, column-major) and either prints their values at a point
 * or times them, with no Python in between.
 *
 *   driver LIB.so eval POINTFILE                 -> "rhs ..." (8) and "jacobian ..." (64)
 *   driver LIB.so time POINTFILE CALLS REPEATS [rhs|jacobian]
 *                                                -> "rhs_ns M" and "jacobian_ns M" (or one)
 *
 * POINTFILE is the format `casadi_timing point` prints (lines `names`, `x`, `u`, `p`).
 * Timing: min(REPEATS, 5) untimed warm-up batches, then REPEATS batches of CALLS calls each,
 * timed with clock_gettime(CLOCK_MONOTONIC); the result is the median over batches of the batch
 * time / CALLS, in ns per call, the same scheme as the Rust side. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define USAGE "usage: driver LIB.so eval POINTFILE | time POINTFILE CALLS REPEATS [rhs|jacobian]"

typedef long long int casadi_int; /* CasADi's default casadi_int */
typedef int (*eval_t)(const double **arg, double **res, casadi_int *iw, double *w, int mem);
typedef int (*work_t)(casadi_int *sz_arg, casadi_int *sz_res, casadi_int *sz_iw,
                      casadi_int *sz_w);

/* One generated function with its work arrays, ready to call at a point. */
typedef struct {
    const char *name;
    eval_t eval;
    const double **arg;
    double **res;
    casadi_int *iw;
    double *w;
    double *out;
    int n_out;
} fun_t;

static void die(const char *msg, const char *what) {
    fprintf(stderr, "driver: %s%s%s\n", msg, what ? ": " : "", what ? what : "");
    exit(2);
}

static void *xmalloc(size_t n) {
    void *p = calloc(n ? n : 1, 1);
    if (!p) die("out of memory", NULL);
    return p;
}

static fun_t load(void *lib, const char *name, int n_out, const double *x, const double *u,
                  const double *p) {
    char buf[64];
    fun_t f;
    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    work_t work;
    f.name = name;
    f.n_out = n_out;
    *(void **)(&f.eval) = dlsym(lib, name);
    snprintf(buf, sizeof buf, "%s_work", name);
    *(void **)(&work) = dlsym(lib, buf);
    if (!f.eval || !work) die("symbol not found", name);
    if (work(&sz_arg, &sz_res, &sz_iw, &sz_w)) die("work size query failed", name);
    if (sz_arg < 3 || sz_res < 1) die("unexpected signature", name);
    f.arg = xmalloc(sizeof(double *) * (size_t)sz_arg);
    f.res = xmalloc(sizeof(double *) * (size_t)sz_res);
    f.iw = xmalloc(sizeof(casadi_int) * (size_t)sz_iw);
    f.w = xmalloc(sizeof(double) * (size_t)sz_w);
    f.out = xmalloc(sizeof(double) * (size_t)n_out);
    f.arg[0] = x;
    f.arg[1] = u;
    f.arg[2] = p;
    f.res[0] = f.out;
    return f;
}

static void call(fun_t *f) {
    if (f->eval(f->arg, f->res, f->iw, f->w, 0)) die("evaluation failed", f->name);
}

/* Reads the numbers after `key` on its line into v (exactly n of them). */
static void read_line(FILE *fp, const char *key, double *v, int n) {
    char line[1 << 16];
    rewind(fp);
    while (fgets(line, sizeof line, fp)) {
        size_t k = strlen(key);
        if (strncmp(line, key, k) == 0 && line[k] == ' ') {
            char *s = line + k, *end;
            for (int i = 0; i < n; i++) {
                v[i] = strtod(s, &end);
                if (end == s) die("too few numbers on line", key);
                s = end;
            }
            strtod(s, &end);
            if (end != s) die("too many numbers on line", key);
            return;
        }
    }
    die("no line", key);
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static double time_ns(fun_t *f, long calls, int repeats) {
    double *per = xmalloc(sizeof(double) * (size_t)repeats), m;
    for (int r = 0; r < (repeats < 5 ? repeats : 5); r++)
        for (long i = 0; i < calls; i++) call(f);
    for (int r = 0; r < repeats; r++) {
        double t0 = now_ns();
        for (long i = 0; i < calls; i++) call(f);
        per[r] = (now_ns() - t0) / (double)calls;
    }
    qsort(per, (size_t)repeats, sizeof(double), cmp);
    m = repeats % 2 ? per[repeats / 2] : 0.5 * (per[repeats / 2 - 1] + per[repeats / 2]);
    free(per);
    return m;
}

static void print_vec(const char *key, const double *v, int n) {
    printf("%s", key);
    for (int i = 0; i < n; i++) printf(" %.17g", v[i]);
    printf("\n");
}

int main(int argc, char **argv) {
    double x[8], u[1], p[60];
    FILE *fp;
    void *lib;
    fun_t rhs, jac;
    if (argc < 4) die(USAGE, NULL);
    fp = fopen(argv[3], "r");
    if (!fp) die("cannot open", argv[3]);
    read_line(fp, "x", x, 8);
    read_line(fp, "u", u, 1);
    read_line(fp, "p", p, 60);
    fclose(fp);
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) die("dlopen failed", dlerror());
    rhs = load(lib, "rhs", 8, x, u, p);
    jac = load(lib, "jacobian", 64, x, u, p);
    if (strcmp(argv[2], "eval") == 0 && argc == 4) {
        call(&rhs);
        call(&jac);
        print_vec("rhs", rhs.out, 8);
        print_vec("jacobian", jac.out, 64);
    } else if (strcmp(argv[2], "time") == 0 && (argc == 6 || argc == 7)) {
        long calls = atol(argv[4]);
        int repeats = atoi(argv[5]);
        const char *which = argc == 7 ? argv[6] : "both";
        if (calls <= 0 || repeats <= 0) die("CALLS and REPEATS must be positive", NULL);
        if (strcmp(which, "both") && strcmp(which, "rhs") && strcmp(which, "jacobian"))
            die("unknown function (rhs or jacobian)", which);
        if (strcmp(which, "jacobian")) printf("rhs_ns %.2f\n", time_ns(&rhs, calls, repeats));
        if (strcmp(which, "rhs")) printf("jacobian_ns %.2f\n", time_ns(&jac, calls, repeats));
    } else {
        die(USAGE, NULL);
    }
    return 0;
}
