/* tlpgen driver: a whole simulation of Eq. 44 in one call (Dormand-Prince 5(4) with dense output,
 * or classical RK4), the sea hooks of the right-hand side's stages, and single right-hand sides.
 *
 * Hand-written; the physics is all in the generated pieces (tlp_model.h) and their order in the
 * generated stage table (tlp_model_stages.h, from derivation/stages.py). The run's inputs and outputs
 * are the structs tlp_run and tlp_out of the generated header (derivation/contract.py), every
 * slot of an output is a TLP_* macro of it, and the exported functions are the contract's
 * FUNCTIONS (prototyped in the header, so the compiler holds this file to them). The wave field at
 * the wet points is a loop over the sea's components, each a generated loop over all wet points,
 * so a regular wave (1 component) and an irregular sea (hundreds) use the same compiled code. A
 * run's state is on the stack, in the caller's buffers or in heap blocks of its own (the sea's
 * per-component workspace; a handle of tlp_open): calls on different runs or handles are
 * reentrant, and since ctypes releases the GIL, several runs can go in parallel threads.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(TLP_VECTOR_MATH) && defined(__GNUC__) && !defined(__clang__)
/* glibc's libmvec has vector variants of these (declared so only under -ffast-math, which
 * we do not use): gcc then runs the generated point loops 2 or 4 points per instruction. */
__attribute__((simd("notinbranch"))) double exp(double);
__attribute__((simd("notinbranch"))) double cos(double);
__attribute__((simd("notinbranch"))) double sin(double);
__attribute__((simd("notinbranch"))) double log(double);
#endif
#include "tlp_model.h"
/* The generated backend is compiled in this translation unit so that its small kernels inline. */
#include TLP_BACKEND_SOURCE
#include "tlp_model_stages.h"

#define TLP_NSTATE_MAX (6 + TLP_MAX_RAD)   /* the body's 6 states and the radiation states */
/* a run's integrated vector: the state, then each direction's sensitivity dy/dp (6; a run with
 * sensitivities has no radiation states) */
#define TLP_NAUG_MAX (TLP_NSTATE_MAX > 6 * (1 + TLP_MAX_SENS) ? TLP_NSTATE_MAX : 6 * (1 + TLP_MAX_SENS))

#if TLP_BOX_FIELDS != 4
#error "box_gather reads a wet-point box's node as 4 floats (TLP_BOX_FIELDS, derivation/contract.py)"
#endif

/* A box's constants for locating a point in it (from its tlp_box, set once per run). */
typedef struct {
    double x0, inv_dx;       /* first x node, m; 1 / node spacing, 1/m */
    long nx, nc;             /* x nodes; x weights per point (x_order + 1) */
    double z_top, inv_depth; /* the depth axis: top z', m; 1 / its depth, 1/m */
    long ns;                 /* depth nodes */
    int graded;              /* 0: nodes equally spaced in z' (grade 1) */
    float g, g2, c4, c2;     /* s(sigma) = (sqrt(g^2 + 4 (1 - g) sigma) - g) / (2 (1 - g)): c4 = 4 (1 - g), c2 = 1 / (2 (1 - g)) */
} tlp_grid_box;

typedef struct {
    const double *p;       /* parameters, TLP_NP */
    long n_comp;           /* wave components */
    const double *comps;   /* n_comp x TLP_NWAVE */
    long n_wind;           /* turbulence samples (0: none) */
    double wind_dt;        /* s between samples */
    const double *wind;    /* u'(t) m/s at t = i wind_dt */
    long n_rhs;            /* evaluations, counted */
    long n_offgrid;        /* wet-point evaluations outside the grid's boxes (summed directly) */
    long kin_n_t;          /* the grid's samples per record (0: the direct sum) */
    double kin_dt;         /* s between them */
    const tlp_box *eta_box, *boxes;
    long n_boxes;
    const long *point_box;
    int hydro;             /* 1: the hull's potential-flow loads */
    const double *exc;     /* n_comp x 6: each component's excitation per m, (Re, Im) x (surge, heave, pitch) */
    long exc_n_t;          /* the excitation history's samples per record (0: summed over the components) */
    double exc_dt;         /* s between them */
    const double *exc_coef;/* (exc_n_t + 5) x 3 quintic B-spline coefficients, periodic */
    long n_rad, n_state;   /* radiation states; the whole state's length, 6 + n_rad */
    const double *rad_a, *rad_b, *rad_c;   /* z' = rad_a z + rad_b q', load -rad_c z */
    long n_sens;           /* design directions followed (forward sensitivities) */
    const double *sens_p;  /* n_sens x TLP_NP: their dp */
    const double *sens_dcomp;   /* n_comp x 2: each component's d (c_re, c_im) / dD (MacCamy-Fuchs) */
    double *sens_body, *sens_tower;   /* their d body (n_sens x TLP_NBODY TLP_NWET), d tower (n_sens x TLP_NTFIELD TLP_NTOWER) */
    tlp_grid_box gb[TLP_MAX_BOXES + 1];   /* 0: the surface box, 1 + b: wet-point box b */
    /* The boxes' slabs: each box's coefficients at one time, interpolated from the record only
     * over the x rows that this right-hand side's points need (windows grow on demand). Slab k:
     * 0 the surface box, then per wet-point box its nodes' 4 fields (2b + 1) and its surface
     * line (2b + 2). */
    double slab_t;                        /* the time the windows hold (NAN: none yet) */
    long slab_m;                          /* its record interval, and its quintic time weights */
    float slab_w[6];
    float *slab;
    long slab_at[2 * TLP_MAX_BOXES + 1];  /* start of slab k in slab */
    long slab_row[2 * TLP_MAX_BOXES + 1]; /* floats per x row */
    long slab_nrow[2 * TLP_MAX_BOXES + 1];/* x rows (nx + x_order - 1) */
    long win_lo[2 * TLP_MAX_BOXES + 1], win_hi[2 * TLP_MAX_BOXES + 1];   /* rows held: [lo, hi) */
    const float *slab_coef[2 * TLP_MAX_BOXES + 1];
    long box_p0[TLP_MAX_BOXES + 1];       /* box b's wet points: box_p0[b] .. box_p0[b + 1] - 1 */
    double box_t[TLP_MAX_BOXES];          /* the time box b's points were located at (their slabs' rows held) */
    /* per wet point, set by the elevations and read by the field of the same right-hand side:
     * its x, its x interval in its box (-1: outside) and the x weights there (weight a of
     * point i at x_w[a TLP_NWET + i], so that the weights of many points are computed at once) */
    double x_at[TLP_NWET];
    int x_cell[TLP_NWET];
    float x_w[6 * TLP_NWET];
    float x_dw[6 * TLP_NWET];   /* with sensitivities: the x weights' derivatives along u, as x_w */
    double *aux;           /* n_comp x 3 depth constants, set once per run */
    double *phase;         /* n_comp x 2 x TLP_NWET: cos, sin of each phase at the wet points, per rhs */
    double body[TLP_NBODY * TLP_NWET];      /* the wet points in the body frame, set once per run */
    double tower[TLP_NTFIELD * TLP_NTOWER];  /* the tower's drag points, set once per run */
} tlp_sea;

static int box_ok(const tlp_box *b, int surface, long n_t)
{
    if (!b || !b->coef || !b->slot || b->nx < 4 || !(b->dx > 0) || (b->x_order != 3 && b->x_order != 5)
        || b->n_t != n_t) return 0;
    if (surface ? (b->ns != 1 || b->nf != 1)
                : (b->ns < 4 || b->nf != TLP_BOX_FIELDS || !(b->depth > 0) || !(b->grade > 0 && b->grade <= 1)
                   || !b->eta_coef)) return 0;
    for (long f = 0; f < b->nf; f++) if (b->slot[f] < -1 || b->slot[f] >= TLP_NKIN) return 0;
    return 1;
}

static int grid_ok(const tlp_sea *s)
{
    if (s->kin_n_t < 6 || !(s->kin_dt > 0) || !box_ok(s->eta_box, 1, s->kin_n_t) || s->n_boxes < 1
        || s->n_boxes > TLP_MAX_BOXES || !s->boxes || !s->point_box)
        return 0;
    for (long b = 0; b < s->n_boxes; b++) if (!box_ok(s->boxes + b, 0, s->kin_n_t)) return 0;
    for (long i = 0; i < TLP_NWET; i++)
        if (s->point_box[i] < 0 || s->point_box[i] >= s->n_boxes || (i && s->point_box[i] < s->point_box[i - 1])) return 0;
    return 1;
}

static void grid_box_init(tlp_grid_box *g, const tlp_box *b)
{
    float gr = (float)b->grade;
    *g = (tlp_grid_box){b->x0, 1.0 / b->dx, b->nx, b->x_order + 1, b->z_top, 1.0 / b->depth, b->ns, b->grade != 1.0,
                        gr, gr * gr, 4.0f * (1.0f - gr), b->grade != 1.0 ? 0.5f / (1.0f - gr) : 0.0f};
}

/* A run's sea: the per-run tables, and the per-component workspace on the heap (an irregular
 * sea's thousands of components would not fit a thread's stack). TLP_STATUS_NOMEM if it cannot
 * be had, TLP_STATUS_BAD_GRID if the kinematics grid is malformed; sea_close frees it. */
static int sea_open(tlp_sea *s, const tlp_run *run)
{
    long n = run->n_comp > 0 ? run->n_comp : 1;
    memset(s, 0, sizeof *s);
    if (!run->p || run->n_comp < 0 || (run->n_comp && !run->comps) || run->n_wind < 0 || (run->n_wind && !run->wind)
        || run->kin_n_t < 0 || run->n_rad < 0 || run->n_rad > TLP_MAX_RAD
        || (run->n_rad && (!run->rad_a || !run->rad_b || !run->rad_c)) || (run->hydro && run->n_comp && !run->exc)
        || run->exc_n_t < 0 || (run->exc_n_t && (run->exc_n_t < 6 || !(run->exc_dt > 0) || !run->exc_coef))
        || run->n_sens < 0 || run->n_sens > TLP_MAX_SENS
        || (run->n_sens && (!run->sens_p || (run->n_comp && !run->sens_dcomp) || run->hydro || run->n_rad)))
        return TLP_STATUS_BAD_RUN;
    s->p = run->p; s->n_comp = run->n_comp; s->comps = run->comps;
    s->n_wind = run->n_wind; s->wind_dt = run->wind_dt; s->wind = run->wind;
    s->kin_n_t = run->kin_n_t; s->kin_dt = run->kin_dt; s->eta_box = run->eta_box; s->boxes = run->boxes;
    s->n_boxes = run->n_boxes; s->point_box = run->point_box; s->slab_t = NAN;
    s->hydro = run->hydro; s->exc = run->exc; s->exc_n_t = run->exc_n_t; s->exc_dt = run->exc_dt;
    s->exc_coef = run->exc_coef; s->n_rad = run->n_rad; s->n_state = 6 + run->n_rad;
    s->rad_a = run->rad_a; s->rad_b = run->rad_b; s->rad_c = run->rad_c;
    s->n_sens = run->n_sens; s->sens_p = run->sens_p; s->sens_dcomp = run->sens_dcomp;
    for (long b = 0; b < TLP_MAX_BOXES; b++) s->box_t[b] = NAN;
    if (s->kin_n_t) {
        if (!grid_ok(s)) return TLP_STATUS_BAD_GRID;
        for (long k = 0; k <= s->n_boxes; k++) grid_box_init(s->gb + k, k ? s->boxes + k - 1 : s->eta_box);
        for (long b = 0, i = 0; b <= s->n_boxes; b++) {
            while (i < TLP_NWET && s->point_box[i] < b) i++;
            s->box_p0[b] = i;
        }
        long at = 0;
        for (long k = 0; k < 2 * s->n_boxes + 1; k++) {
            const tlp_box *x = k ? s->boxes + (k - 1) / 2 : s->eta_box;
            int line = k % 2 == 0;
            s->slab_coef[k] = line && k ? x->eta_coef : x->coef;
            s->slab_nrow[k] = x->nx + x->x_order - 1;
            s->slab_row[k] = line ? 1 : (x->ns + 2) * 4;
            s->slab_at[k] = at;
            at += s->slab_nrow[k] * s->slab_row[k];
        }
        s->slab = malloc(sizeof(float) * (size_t)at);
        if (!s->slab) return TLP_STATUS_NOMEM;
    }
    s->aux = malloc(sizeof(double) * (size_t)n * (3 + 2 * TLP_NWET));
    if (!s->aux) { free(s->slab); return TLP_STATUS_NOMEM; }
    s->phase = s->aux + 3 * n;
    tlp_model_body_points(s->p, s->body);
    tlp_model_tower_points(s->p, s->tower);
    if (s->n_sens) {
        const long nb = TLP_NBODY * TLP_NWET, nt = TLP_NTFIELD * TLP_NTOWER;
        s->sens_body = malloc(sizeof(double) * (size_t)(s->n_sens * (nb + nt)));
        if (!s->sens_body) { free(s->aux); free(s->slab); return TLP_STATUS_NOMEM; }
        s->sens_tower = s->sens_body + s->n_sens * nb;
        for (long k = 0; k < s->n_sens; k++) {
            tlp_model_body_points_jvp(s->p, s->sens_p + TLP_NP * k, s->sens_body + nb * k);
            tlp_model_tower_points_jvp(s->p, s->sens_p + TLP_NP * k, s->sens_tower + nt * k);
        }
    }
    for (long c = 0; c < s->n_comp; c++) tlp_model_constants(s->comps + TLP_NWAVE * c, s->p, s->aux + 3 * c);
    return TLP_STATUS_OK;
}

static void sea_close(tlp_sea *s)
{
    free(s->aux);
    free(s->slab);
    free(s->sens_body);
}

/* -- the precomputed grid (tlpgen/kinematics.py) ------------------------------------------- */
typedef float tlp_v8f __attribute__((vector_size(32)));

/* Cubic B-spline weights of the coefficients i - 1 .. i + 2 at fraction u of interval i, into
 * w[0], w[stride], ... (stride TLP_NWET: the weights of many points, computed in one loop). */
static inline void bspline3(float u, float *w, long stride)
{
    const float u2 = u * u, u3 = u2 * u, v = 1.0f - u, k = 1.0f / 6.0f;
    w[0] = v * v * v * k;
    w[stride] = (3.0f * u3 - 6.0f * u2 + 4.0f) * k;
    w[2 * stride] = (-3.0f * u3 + 3.0f * u2 + 3.0f * u + 1.0f) * k;
    w[3 * stride] = u3 * k;
}

/* Quintic B-spline weights of the coefficients i - 2 .. i + 3 at fraction u of interval i, into
 * w[0], w[stride], ... */
static inline void bspline5(float u, float *w, long stride)
{
    const float u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u, v = 1.0f - u, v2 = v * v, k = 1.0f / 120.0f;
    w[0] = v2 * v2 * v * k;
    w[stride] = (26.0f - 50.0f * u + 20.0f * u2 + 20.0f * u3 - 20.0f * u4 + 5.0f * u5) * k;
    w[2 * stride] = (66.0f - 60.0f * u2 + 30.0f * u4 - 10.0f * u5) * k;
    w[3 * stride] = (26.0f + 50.0f * u + 20.0f * u2 - 20.0f * u3 - 20.0f * u4 + 10.0f * u5) * k;
    w[4 * stride] = (1.0f + 5.0f * u + 10.0f * u2 + 10.0f * u3 + 5.0f * u4 - 5.0f * u5) * k;
    w[5 * stride] = u5 * k;
}

/* The derivatives along u of bspline3's and bspline5's weights (per unit of u: times the inverse
 * node spacing for a derivative in metres). */
static inline void bspline3_du(float u, float *w, long stride)
{
    const float u2 = u * u, v = 1.0f - u;
    w[0] = -0.5f * v * v;
    w[stride] = 1.5f * u2 - 2.0f * u;
    w[2 * stride] = -1.5f * u2 + u + 0.5f;
    w[3 * stride] = 0.5f * u2;
}

static inline void bspline5_du(float u, float *w, long stride)
{
    const float u2 = u * u, u3 = u2 * u, u4 = u3 * u, v = 1.0f - u, v2 = v * v, k = 1.0f / 120.0f;
    w[0] = -5.0f * v2 * v2 * k;
    w[stride] = (-50.0f + 40.0f * u + 60.0f * u2 - 80.0f * u3 + 25.0f * u4) * k;
    w[2 * stride] = (-120.0f * u + 120.0f * u3 - 50.0f * u4) * k;
    w[3 * stride] = (50.0f + 40.0f * u - 60.0f * u2 - 80.0f * u3 + 50.0f * u4) * k;
    w[4 * stride] = (5.0f + 20.0f * u + 30.0f * u2 + 20.0f * u3 - 25.0f * u4) * k;
    w[5 * stride] = 5.0f * u4 * k;
}

/* r in units of the node spacing from the first of n nodes: interval i in [0, n - 2] and its
 * fraction u; 0 if r is outside [0, n - 1] (or NaN). */
static inline int locate(double r, long n, long *i, float *u)
{
    if (!(r >= 0.0 && r <= (double)(n - 1))) return 0;
    long k = (long)r;
    if (k > n - 2) k = n - 2;
    *i = k;
    *u = (float)(r - (double)k);
    return 1;
}

/* The slabs at time t: the record's interval m and its quintic time weights (the coefficients
 * m - 2 .. m + 3, rows m .. m + 5 of the periodic record); every window emptied. Kept if the slabs already hold t (the channels'
 * reference point at the same t, the field after the elevations). */
static inline void slab_time(tlp_sea *s, double t)
{
    if (t == s->slab_t) return;
    double n = (double)s->kin_n_t, r = t / s->kin_dt;
    r -= n * floor(r / n);
    long k = (long)r;
    if (k > s->kin_n_t - 1) k = s->kin_n_t - 1;
    s->slab_m = k;
    bspline5((float)(r - (double)k), s->slab_w, 1);
    for (long j = 0; j < 2 * s->n_boxes + 1; j++) s->win_lo[j] = s->win_hi[j] = 0;
    s->slab_t = t;
}

/* Rows [r0, r1) of slab k interpolated in time: slab[j] = sum_k w[k] coef[(m + k) len + j]. */
static void slab_fill(tlp_sea *s, long k, long r0, long r1)
{
    const long len = s->slab_nrow[k] * s->slab_row[k], j0 = r0 * s->slab_row[k], j1 = r1 * s->slab_row[k];
    const float *q0 = s->slab_coef[k] + s->slab_m * len, *q1 = q0 + len, *q2 = q1 + len, *q3 = q2 + len,
                *q4 = q3 + len, *q5 = q4 + len;
    const float *w = s->slab_w;
    float *o = s->slab + s->slab_at[k];
    for (long j = j0; j < j1; j++)
        o[j] = (w[0] * q0[j] + w[1] * q1[j]) + (w[2] * q2[j] + w[3] * q3[j]) + (w[4] * q4[j] + w[5] * q5[j]);
}

/* Make slab k hold rows [r0, r1) (within its rows) at the slabs' time: the window grows to
 * cover them, filling only what it did not hold. */
static void slab_rows(tlp_sea *s, long k, long r0, long r1)
{
    long lo = s->win_lo[k], hi = s->win_hi[k];
    if (r0 < 0) r0 = 0;
    if (r1 > s->slab_nrow[k]) r1 = s->slab_nrow[k];
    if (r0 >= r1 || (r0 >= lo && r1 <= hi)) return;
    if (lo >= hi) lo = hi = s->win_lo[k] = s->win_hi[k] = r0;   /* empty: grow from r0 */
    if (r0 < lo) { slab_fill(s, k, r0, lo); s->win_lo[k] = r0; }
    if (r1 > hi) { slab_fill(s, k, hi, r1); s->win_hi[k] = r1; }
}

/* Points p0 .. p1 - 1 at x in a box's x nodes, many at once: x_cell[i] their intervals (-1
 * outside, or NaN) and x_w[a TLP_NWET + i] their nc weights; *lo, *hi the range of the cells. */
static void x_locate(tlp_sea *s, const tlp_grid_box *g, long p0, long p1, const double *x, long *lo, long *hi)
{
    const double x0 = g->x0, idx = g->inv_dx, top = (double)(g->nx - 1);
    const int kmax = (int)g->nx - 2;
    int mn = (int)g->nx, mx = -1, *cell = s->x_cell;
    float u[TLP_NWET], *w = s->x_w;
#pragma omp simd
    for (long i = p0; i < p1; i++) {
        const double r = (x[i] - x0) * idx;
        double rr = r >= 0.0 ? r : 0.0;      /* outside (or NaN): 0, and cell -1 (written so that it vectorises) */
        rr = rr <= top ? rr : 0.0;
        int k = (int)rr;
        k = k > kmax ? kmax : k;
        u[i] = (float)(rr - (double)k);
        cell[i] = (r >= 0.0) & (r <= top) ? k : -1;
        s->x_at[i] = x[i];
    }
    for (long i = p0; i < p1; i++)
        if (cell[i] >= 0) { mn = cell[i] < mn ? cell[i] : mn; mx = cell[i] > mx ? cell[i] : mx; }
    if (g->nc == 6) {
#pragma omp simd
        for (long i = p0; i < p1; i++) bspline5(u[i], w + i, TLP_NWET);
    } else {
#pragma omp simd
        for (long i = p0; i < p1; i++) bspline3(u[i], w + i, TLP_NWET);
    }
    if (s->n_sens) {   /* a run's sensitivities: the weights' derivatives along x too (per unit of u) */
        float *dw = s->x_dw;
        if (g->nc == 6)
            for (long i = p0; i < p1; i++) bspline5_du(u[i], dw + i, TLP_NWET);
        else
            for (long i = p0; i < p1; i++) bspline3_du(u[i], dw + i, TLP_NWET);
    }
    *lo = mn;
    *hi = mx;
}

/* Points 0 .. n - 1 at z' in a box's depth nodes, many at once: zc[i] their intervals (-1
 * outside, or NaN) and zw[a TLP_NWET + i] their 4 weights; with zdw (not NULL) the weights'
 * derivatives along z' there (1/m). sigma = (z_top - z') / depth, and the node coordinate
 * s(sigma) inverts the grading (tlpgen/kinematics.py, Depth): r = (ns - 1) s, dr/dz' =
 * -(ns - 1) s'(sigma) / depth, s' = c2 c4 / (2 sqrt(g^2 + c4 sigma)) (1 ungraded). */
static void z_locate(const tlp_grid_box *g, long n, const double *zs, int *zc, float *zw, float *zdw)
{
    const double ztop = g->z_top, idp = g->inv_depth;
    const float gg = g->g, g2 = g->g2, c4 = g->c4, c2 = g->c2, top = (float)(g->ns - 1);
    const int kmax = (int)g->ns - 2;
    float r[TLP_NWET], u[TLP_NWET];
    if (g->graded) {
#pragma omp simd
        for (long i = 0; i < n; i++) {
            float sig = (float)((ztop - zs[i]) * idp), a = g2 + c4 * sig;
            r[i] = (sqrtf(a > 0.0f ? a : 0.0f) - gg) * c2 * top;   /* (fmaxf would not vectorise) */
        }
    } else {
#pragma omp simd
        for (long i = 0; i < n; i++) r[i] = (float)((ztop - zs[i]) * idp) * top;
    }
#pragma omp simd
    for (long i = 0; i < n; i++) {
        const float x = r[i];
        float rr = x >= 0.0f ? x : 0.0f;      /* outside (or NaN): 0, and zc -1 (written so that it vectorises) */
        rr = rr <= top ? rr : 0.0f;
        int k = (int)rr;
        k = k > kmax ? kmax : k;
        zc[i] = (x >= 0.0f) & (x <= top) ? k : -1;
        u[i] = rr - (float)k;
        bspline3(u[i], zw + i, TLP_NWET);
    }
    if (zdw)
        for (long i = 0; i < n; i++) {   /* dr/dz'; a graded axis's root sqrt(g^2 + c4 sigma) is r / (c2 top) + g */
            float dr = -(float)idp * top;
            if (g->graded) {
                const float root = r[i] / (c2 * top) + gg;
                dr *= c2 * c4 * 0.5f / (root > 0.0f ? root : 1.0f);
            }
            bspline3_du(u[i], zdw + i, TLP_NWET);
            for (int a = 0; a < 4; a++) zdw[a * TLP_NWET + i] *= dr;
        }
}

/* A surface line at one time, at x interval i with weights w[a stride] (nc of them). */
static inline float line_eval(const float *line, long nc, long i, const float *w, long stride)
{
    const float *q = line + i;
    float e = (w[0] * q[0] + w[stride] * q[1]) + (w[2 * stride] * q[2] + w[3 * stride] * q[3]);
    return nc == 6 ? e + (w[4 * stride] * q[4] + w[5 * stride] * q[5]) : e;
}

/* The direct sum at one point (x, z'): its elevation, or its kinematics, added to out (stride n);
 * with d (not NULL: a run's sensitivities) written there instead with their derivatives (the
 * elevation's d/dx at d[stride]; the field's in field_d's layout, field j's derivative a at
 * d[((a + 1) TLP_NKIN + j) stride]). */
static void direct_elevation(const tlp_sea *s, const double *tr, double x, double *out, long stride, double *d)
{
    double eta[2] = {0.0, 0.0};
    for (long c = 0; c < s->n_comp; c++) {
        if (d) tlp_model_surface_dx(s->comps + TLP_NWAVE * c, tr, 1, &x, eta);
        else tlp_model_surface(s->comps + TLP_NWAVE * c, tr, 1, &x, eta);
    }
    if (d) { d[0] = eta[0]; d[stride] = eta[1]; }
    else *out += eta[0];
}

static void direct_field(const tlp_sea *s, const double *tr, double x, double zs, double *out, long stride, double *d)
{
    double ph[2], kin[4 * TLP_NKIN] = {0.0};
    for (long c = 0; c < s->n_comp; c++) {
        tlp_model_phases(s->comps + TLP_NWAVE * c, tr, 1, &x, ph);
        if (d)
            tlp_model_field_d(s->comps + TLP_NWAVE * c, s->aux + 3 * c, tr, s->p, s->sens_dcomp + 2 * c, 1, &zs, ph,
                              ph + 1, kin);
        else
            tlp_model_field(s->comps + TLP_NWAVE * c, s->aux + 3 * c, tr, s->p, 1, &zs, ph, ph + 1, kin);
    }
    if (d) for (int f = 0; f < 4 * TLP_NKIN; f++) d[f * stride] = kin[f];
    else for (int f = 0; f < TLP_NKIN; f++) out[f * stride] += kin[f];
}

/* The free surface at the probe (and the reference point) from the surface box; a point
 * outside gets the direct sum. With d_out (not NULL: a run's sensitivities) the values go there
 * instead, and their d/dx after them (at d_out[n + i]). */
static void grid_surface(tlp_sea *s, const double *tr, long n, const double *x, double *out, double *d_out)
{
    const tlp_grid_box *g = s->gb;
    slab_time(s, tr[0]);
    for (long i = 0; i < n; i++) {
        long cell;
        float u, w[6], dw[6];
        if (locate((x[i] - g->x0) * g->inv_dx, g->nx, &cell, &u)) {
            if (g->nc == 6) bspline5(u, w, 1); else bspline3(u, w, 1);
            slab_rows(s, 0, cell, cell + g->nc);
            const float *line = s->slab + s->slab_at[0];
            const double e = tr[1] * line_eval(line, g->nc, cell, w, 1);
            if (!d_out) { out[i] += e; continue; }
            if (g->nc == 6) bspline5_du(u, dw, 1); else bspline3_du(u, dw, 1);
            d_out[i] = e;
            d_out[n + i] = tr[1] * g->inv_dx * line_eval(line, g->nc, cell, dw, 1);
        } else {
            direct_elevation(s, tr, x[i], out + i, n, d_out ? d_out + i : NULL);
            s->n_offgrid++;
        }
    }
}

/* Box b's points at x (the slabs at their time): their x intervals and weights at once, and
 * the box's slabs (line and nodes) over the rows they need. */
static void box_locate(tlp_sea *s, long b, const double *x)
{
    const tlp_grid_box *g = s->gb + 1 + b;
    long lo, hi;
    x_locate(s, g, s->box_p0[b], s->box_p0[b + 1], x, &lo, &hi);
    slab_rows(s, 2 + 2 * b, lo, hi + g->nc);
    slab_rows(s, 1 + 2 * b, lo, hi + g->nc);
    s->box_t[b] = s->slab_t;
}

/* The wet points' elevations from their boxes' lines: per box its points located (the field
 * that follows reuses them), then each point's sum. A point outside gets the direct sum. With
 * d_out (not NULL: a run's sensitivities) the values go there instead, and their d/dx after them. */
static void grid_elevations(tlp_sea *s, const double *tr, long n, const double *x, double *out, double *d_out)
{
    slab_time(s, tr[0]);   /* n is TLP_NWET: the stage table passes every wet point */
    for (long b = 0; b < s->n_boxes; b++) {
        const tlp_grid_box *g = s->gb + 1 + b;
        const long p0 = s->box_p0[b], p1 = s->box_p0[b + 1];
        box_locate(s, b, x);
        const float *line = s->slab + s->slab_at[2 + 2 * b];
        long outside = 0;
        for (long i = p0; i < p1; i++) {
            if (s->x_cell[i] < 0) { outside++; continue; }
            const double e = tr[1] * line_eval(line, g->nc, s->x_cell[i], s->x_w + i, TLP_NWET);
            if (!d_out) { out[i] += e; continue; }
            d_out[i] = e;
            d_out[n + i] = tr[1] * g->inv_dx * line_eval(line, g->nc, s->x_cell[i], s->x_dw + i, TLP_NWET);
        }
        for (long i = p0; outside && i < p1; i++)
            if (s->x_cell[i] < 0) {
                direct_elevation(s, tr, x[i], out + i, n, d_out ? d_out + i : NULL);
                s->n_offgrid++;
                outside--;
            }
    }
}

/* Points p0 .. p1 - 1 of a box from its slab at one time: for each, the 4 depth nodes' 4 fields
 * (16 contiguous floats) at each of its NC x nodes, weighted in x (x_w) and then in depth (zw),
 * times scale added to dst[f][i]; with ddx (not NULL, a run's sensitivities) also the derivatives
 * along x (the x weights' derivatives x_dw times inv_dx) into ddx[f][i] and along z' (the depth
 * weights' zdw) into ddz[f][i]. Points outside (x_cell or zc -1) are skipped: the count of them
 * is returned. NC is a constant at each call, so the x loop unrolls. */
static inline long box_gather(const tlp_sea *s, const float *slab, long xs, const long NC, long p0, long p1,
                              const int *zc, const float *zw, const float *zdw, double *const *dst,
                              double *const *ddx, double *const *ddz, double scale, double inv_dx)
{
    long outside = 0;
    for (long i = p0; i < p1; i++) {
        const long j = i - p0;
        if (s->x_cell[i] < 0 || zc[j] < 0) { outside++; continue; }
        const float *q = slab + s->x_cell[i] * xs + zc[j] * 4, *wx = s->x_w + i, *dwx = s->x_dw + i;
        /* depth nodes j - 1, j (01) and j + 1, j + 2 (23), 4 fields each; even and odd x nodes apart */
        tlp_v8f e01 = {0.0f}, e23 = {0.0f}, o01 = {0.0f}, o23 = {0.0f};
        tlp_v8f de01 = {0.0f}, de23 = {0.0f}, do01 = {0.0f}, do23 = {0.0f};
        for (long a = 0; a < NC; a += 2, q += 2 * xs) {
            tlp_v8f v01, v23, u01, u23;
            memcpy(&v01, q, 32); memcpy(&v23, q + 8, 32); memcpy(&u01, q + xs, 32); memcpy(&u23, q + xs + 8, 32);
            e01 += wx[a * TLP_NWET] * v01; e23 += wx[a * TLP_NWET] * v23;
            o01 += wx[(a + 1) * TLP_NWET] * u01; o23 += wx[(a + 1) * TLP_NWET] * u23;
            if (ddx) {
                de01 += dwx[a * TLP_NWET] * v01; de23 += dwx[a * TLP_NWET] * v23;
                do01 += dwx[(a + 1) * TLP_NWET] * u01; do23 += dwx[(a + 1) * TLP_NWET] * u23;
            }
        }
        const float w0 = zw[j], w1 = zw[TLP_NWET + j], w2 = zw[2 * TLP_NWET + j], w3 = zw[3 * TLP_NWET + j];
        tlp_v8f wa = {w0, w0, w0, w0, w1, w1, w1, w1}, wb = {w2, w2, w2, w2, w3, w3, w3, w3};
        tlp_v8f t = (e01 + o01) * wa + (e23 + o23) * wb;
        for (int f = 0; f < 4; f++) dst[f][i] += scale * (double)(t[f] + t[4 + f]);
        if (ddx) {
            const float z0 = zdw[j], z1 = zdw[TLP_NWET + j], z2 = zdw[2 * TLP_NWET + j], z3 = zdw[3 * TLP_NWET + j];
            tlp_v8f za = {z0, z0, z0, z0, z1, z1, z1, z1}, zb = {z2, z2, z2, z2, z3, z3, z3, z3};
            tlp_v8f tx = (de01 + do01) * wa + (de23 + do23) * wb, tz = (e01 + o01) * za + (e23 + o23) * zb;
            for (int f = 0; f < 4; f++) {
                ddx[f][i] += scale * inv_dx * (double)(tx[f] + tx[4 + f]);
                ddz[f][i] += scale * (double)(tz[f] + tz[4 + f]);
            }
        }
    }
    return outside;
}

/* The wet points' kinematics from their boxes: per box its points located (as the elevations
 * left them, unless x moved), their depth intervals and weights at once, then their sums
 * (box_gather). A point outside gets the direct sum. With d_out (not NULL: a run's
 * sensitivities) the values go there instead, and their derivatives after them (field_d's layout). */
static void grid_field(tlp_sea *s, const double *tr, long n, const double *x, const double *zs, double *out,
                       double *d_out)
{
    slab_time(s, tr[0]);
    if (d_out) out = d_out;
    for (long b = 0; b < s->n_boxes; b++) {
        const tlp_grid_box *g = s->gb + 1 + b;
        const long p0 = s->box_p0[b], p1 = s->box_p0[b + 1], xs = (g->ns + 2) * 4;
        if (s->box_t[b] != s->slab_t || memcmp(s->x_at + p0, x + p0, sizeof(double) * (size_t)(p1 - p0)))
            box_locate(s, b, x);   /* not where the elevations left them */
        int zc[TLP_NWET];
        float zw[4 * TLP_NWET], zdw[4 * TLP_NWET];
        z_locate(g, p1 - p0, zs + p0, zc, zw, d_out ? zdw : NULL);
        const float *slab = s->slab + s->slab_at[1 + 2 * b];
        double unused[TLP_NWET] = {0.0}, *dst[4], *ddx[4], *ddz[4];    /* each field's output rows (no slot: unused) */
        for (int f = 0; f < 4; f++) {
            const long k = s->boxes[b].slot[f];
            dst[f] = k >= 0 ? out + k * n : unused;
            ddx[f] = k >= 0 && d_out ? d_out + (TLP_NKIN + k) * n : unused;
            ddz[f] = k >= 0 && d_out ? d_out + (2 * TLP_NKIN + k) * n : unused;
        }
        double *const *dd = d_out ? ddx : NULL;
        long outside = g->nc == 6 ? box_gather(s, slab, xs, 6, p0, p1, zc, zw, zdw, dst, dd, ddz, tr[1], g->inv_dx)
                                  : box_gather(s, slab, xs, 4, p0, p1, zc, zw, zdw, dst, dd, ddz, tr[1], g->inv_dx);
        for (long i = p0; outside && i < p1; i++)
            if (s->x_cell[i] < 0 || zc[i - p0] < 0) {
                direct_field(s, tr, x[i], zs[i], out + i, n, d_out ? d_out + i : NULL);
                s->n_offgrid++;
                outside--;
            }
    }
}

/* The sea hooks with their spatial derivatives at the points, for a run's sensitivities
 * (derivation/tangents.py): each adds its value to out as the hook does, and writes into d_out its
 * value and then its derivatives (d eta / dx; or d kin / dx, d kin / dz', d kin / dD), summed over the
 * components (or from the grid's B-splines and their derivatives: d kin / dD is then 0, and
 * tlpgen/sim.py refuses a direction that moves D with MacCamy-Fuchs on a grid), value j of point i
 * at d_out[j n + i], derivative a after it at d_out[((a + 1) m + j) n + i] (m the hook's outputs per point). */
static void sea_d_add(long m, long n, const double *d_out, double *out)
{
    for (long j = 0; j < m * n; j++) out[j] += d_out[j];
}

static void surface_d(tlp_sea *s, const double *tr, long n, const double *x, double *out, double *d_out)
{
    memset(d_out, 0, sizeof(double) * (size_t)(2 * n));
    if (s->kin_n_t) grid_surface(s, tr, n, x, out, d_out);
    else for (long c = 0; c < s->n_comp; c++) tlp_model_surface_dx(s->comps + TLP_NWAVE * c, tr, n, x, d_out);
    sea_d_add(1, n, d_out, out);
}

static void elevations_d(tlp_sea *s, const double *tr, long n, const double *x, double *out, double *d_out)
{
    memset(d_out, 0, sizeof(double) * (size_t)(2 * n));
    if (s->kin_n_t) grid_elevations(s, tr, n, x, out, d_out);
    else
        for (long c = 0; c < s->n_comp; c++) {   /* the phases kept for the field */
            double *ph = s->phase + 2 * TLP_NWET * c;
            tlp_model_phases(s->comps + TLP_NWAVE * c, tr, n, x, ph);
            tlp_model_elevations_dx(s->comps + TLP_NWAVE * c, tr, n, ph, ph + n, d_out);
        }
    sea_d_add(1, n, d_out, out);
}

static void field_d(tlp_sea *s, const double *tr, long n, const double *x, const double *zs, double *out,
                    double *d_out)
{
    memset(d_out, 0, sizeof(double) * (size_t)(4 * TLP_NKIN * n));
    if (s->kin_n_t) grid_field(s, tr, n, x, zs, out, d_out);
    else
        for (long c = 0; c < s->n_comp; c++) {   /* the phases the elevations left */
            const double *ph = s->phase + 2 * TLP_NWET * c;
            tlp_model_field_d(s->comps + TLP_NWAVE * c, s->aux + 3 * c, tr, s->p, s->sens_dcomp + 2 * c, n, zs, ph,
                              ph + n, d_out);
        }
    sea_d_add(TLP_NKIN, n, d_out, out);
}

/* The sea hooks of the stage table: the wave field from the grid, or summed over the components;
 * with d_out (not NULL) also its spatial derivatives (surface_d, elevations_d, field_d). The
 * direct elevations keep each component's phases at the points (cos, sin) for the field. */
static void tlp_sea_surface(void *sea, const double *tr, long n, const double *x, double *out, double *d_out)
{
    tlp_sea *s = sea;
    if (d_out) { surface_d(s, tr, n, x, out, d_out); return; }
    if (s->kin_n_t) { grid_surface(s, tr, n, x, out, NULL); return; }
    for (long c = 0; c < s->n_comp; c++) tlp_model_surface(s->comps + TLP_NWAVE * c, tr, n, x, out);
}

static void tlp_sea_elevations(void *sea, const double *tr, long n, const double *x, double *out, double *d_out)
{
    tlp_sea *s = sea;
    if (d_out) { elevations_d(s, tr, n, x, out, d_out); return; }
    if (s->kin_n_t) { grid_elevations(s, tr, n, x, out, NULL); return; }
    for (long c = 0; c < s->n_comp; c++) {
        double *ph = s->phase + 2 * TLP_NWET * c;
        tlp_model_phases(s->comps + TLP_NWAVE * c, tr, n, x, ph);
        tlp_model_elevations(s->comps + TLP_NWAVE * c, tr, n, ph, out);
    }
}

static void tlp_sea_field(void *sea, const double *tr, long n, const double *x, const double *zs, double *out,
                          double *d_out)
{
    tlp_sea *s = sea;
    if (d_out) { field_d(s, tr, n, x, zs, out, d_out); return; }
    if (s->kin_n_t) { grid_field(s, tr, n, x, zs, out, NULL); return; }
    for (long c = 0; c < s->n_comp; c++) {
        const double *ph = s->phase + 2 * TLP_NWET * c;
        tlp_model_field(s->comps + TLP_NWAVE * c, s->aux + 3 * c, tr, s->p, n, zs, ph, ph + n, out);
    }
}

static double turbulence_at(const tlp_sea *s, double t)
{
    if (s->n_wind <= 0) return 0.0;
    double u = t / s->wind_dt;
    if (u <= 0) return s->wind[0];
    long i = (long)u;
    if (i >= s->n_wind - 1) return s->wind[s->n_wind - 1];
    double f = u - (double)i;
    return (1 - f) * s->wind[i] + f * s->wind[i + 1];
}

/* The hull's potential-flow loads at (t, y) (MODEL.md section 7.2): the first-order excitation,
 * ramped with the waves, from its history (a quintic B-spline in time over the periodic record)
 * or summed over the components, Re(A X e^(i (phase - omega t))) at x = 0; and the radiation
 * memory's -rad_c z. exc and rad (3 each) receive them; 0 without potential flow. */
static void hydro_loads(const tlp_sea *s, double t, const double *y, double *exc, double *rad)
{
    for (int d = 0; d < 3; d++) exc[d] = rad[d] = 0.0;
    if (!s->hydro) return;
    double tt = t, r;
    tlp_model_ramp(&tt, s->p, &r);
    if (s->exc_n_t) {
        double n = (double)s->exc_n_t, u = t / s->exc_dt;
        u -= n * floor(u / n);
        long m = (long)u;
        if (m > s->exc_n_t - 1) m = s->exc_n_t - 1;
        float w[6];
        bspline5((float)(u - (double)m), w, 1);
        for (int k = 0; k < 6; k++)
            for (int d = 0; d < 3; d++) exc[d] += (double)w[k] * s->exc_coef[3 * (m + k) + d];
    } else {
        for (long c = 0; c < s->n_comp; c++) {
            const double *cp = s->comps + TLP_NWAVE * c, *x = s->exc + 6 * c;
            const double th = cp[3] - cp[1] * t, cs = cos(th), sn = sin(th);
            for (int d = 0; d < 3; d++) exc[d] += cp[0] * (x[2 * d] * cs - x[2 * d + 1] * sn);
        }
    }
    for (int d = 0; d < 3; d++) exc[d] *= r;
    for (long k = 0; k < s->n_rad; k++)
        for (int d = 0; d < 3; d++) rad[d] -= s->rad_c[s->n_rad * d + k] * y[6 + k];
}

/* f = (q', q'', z') at (t, y) (n_state values); acc (TLP_NACC) and eta_c (may be NULL) receive the
 * loads and the free surface, hl (may be NULL) the potential-flow loads (excitation 3, radiation 3).
 * With n_dir (the run's n_sens, or 0), y and f go on with each direction's sensitivity s (6) and its
 * rate s' = f_y s + f_p dp (the stages in tangent mode). */
static void rhs(tlp_sea *s, double t, const double *y, double *f, double *acc, double *eta_c, double *hl, long n_dir)
{
    double loads[6], hydro[3], dacc[TLP_MAX_SENS * TLP_NACC];
    hydro_loads(s, t, y, loads, loads + 3);
    for (int d = 0; d < 3; d++) hydro[d] = loads[d] + loads[3 + d];
    tlp_model_rhs_stages(s->p, s->body, s->tower, s, t, y, turbulence_at(s, t), hydro, acc, eta_c,
                         n_dir, s->sens_p, s->sens_body, s->sens_tower, y + s->n_state, dacc);
    f[0] = y[3]; f[1] = y[4]; f[2] = y[5];
    f[3] = acc[TLP_ACC_QDD_SURGE]; f[4] = acc[TLP_ACC_QDD_HEAVE]; f[5] = acc[TLP_ACC_QDD_PITCH];
    for (long k = 0; k < n_dir; k++) {
        const double *sk = y + s->n_state + 6 * k, *ak = dacc + TLP_NACC * k;
        double *fk = f + s->n_state + 6 * k;
        fk[0] = sk[3]; fk[1] = sk[4]; fk[2] = sk[5];
        fk[3] = ak[TLP_ACC_QDD_SURGE]; fk[4] = ak[TLP_ACC_QDD_HEAVE]; fk[5] = ak[TLP_ACC_QDD_PITCH];
    }
    for (long k = 0; k < s->n_rad; k++) {
        double v = 0.0;
        for (long j = 0; j < s->n_rad; j++) v += s->rad_a[s->n_rad * k + j] * y[6 + j];
        for (int d = 0; d < 3; d++) v += s->rad_b[3 * k + d] * y[3 + d];
        f[6 + k] = v;
    }
    if (hl) memcpy(hl, loads, sizeof loads);
    s->n_rhs++;
}

/* One output row of channels (TLP_NCHAN) at (t, y), in the contract's order: q'' and the loads,
 * the free surface at the column and at the reference point x = 0 (the sea hooks), the
 * potential-flow loads, and the algebraic outputs of the state (the generated outputs piece:
 * tensions, hub wind, ...); f (n_state) receives f(t, y). */
static void channel_row(tlp_sea *s, double t, const double *y, double *row, double *f)
{
    double tr[2] = {t, 0.0}, x_ref = 0.0, u_turb = turbulence_at(s, t);
    rhs(s, t, y, f, row + TLP_CH_ACC, row + TLP_CH_ETA_COLUMN, row + TLP_CH_HYDRO, 0);
    tlp_model_ramp(&t, s->p, tr + 1);
    row[TLP_CH_ETA_REF] = 0.0;
    tlp_sea_surface(s, tr, 1, &x_ref, row + TLP_CH_ETA_REF, NULL);
    tlp_model_outputs(y, y + 3, &u_turb, s->p, row + TLP_CH_OUTPUTS);
}

/* A persistent handle on a run (derivation/contract.py: FUNCTIONS): its sea opened once, for the
 * single right-hand sides the runtime asks for (finite differences, harmonic balance, tests).
 * One handle serves one thread at a time (its slabs are a cache of the last time asked). */
int tlp_open(const tlp_run *run, void **handle)
{
    if (!handle) return TLP_STATUS_BAD_RUN;
    *handle = NULL;
    if (!run) return TLP_STATUS_BAD_RUN;
    tlp_sea *s = malloc(sizeof *s);
    if (!s) return TLP_STATUS_NOMEM;
    int status = sea_open(s, run);
    if (status) { free(s); return status; }
    *handle = s;
    return TLP_STATUS_OK;
}

void tlp_close(void *handle)
{
    if (!handle) return;
    sea_close(handle);
    free(handle);
}

/* One right-hand side: f (n_state, which must be the run's 6 + n_rad) and its channel row (TLP_NCHAN). */
int tlp_rhs(void *handle, double t, long n_state, const double *y, double *f, double *row)
{
    if (!handle || n_state != ((tlp_sea *)handle)->n_state) return TLP_STATUS_BAD_RUN;
    channel_row(handle, t, y, row, f);
    return TLP_STATUS_OK;
}

/* Many right-hand sides at once (finite differences, benchmarks): y, f are n x n_state; on a
 * handle with sensitivities n_state may be the state's and 6 per direction, each row's
 * directions' s then receiving s' = f_y s + f_p dp (their tangents, tests/test_time_gradients.py). */
int tlp_rhs_many(void *handle, long n, long n_state, const double *t, const double *y, double *f)
{
    const tlp_sea *s = handle;
    if (!s || n < 0 || (n_state != s->n_state && n_state != s->n_state + 6 * s->n_sens)) return TLP_STATUS_BAD_RUN;
    const long n_dir = n_state == s->n_state ? 0 : s->n_sens;
    double acc[TLP_NACC];
    for (long i = 0; i < n; i++) rhs(handle, t[i], y + n_state * i, f + n_state * i, acc, NULL, NULL, n_dir);
    return TLP_STATUS_OK;
}

/* Each leg's top tension at n states y (n x 6), tension (n x TLP_NLEGS), and with n_dir > 0 its
 * tangents T_q s + T_p dp (the generated tensions_qp) along each row's sensitivities s (n x n_dir
 * x 6) and the directions' dp (n_dir x TLP_NP): d_tension (n x TLP_NLEGS x n_dir); 0 where the
 * tendon is slack (its |force| 0 nearby, whose sqrt's derivative is 0/0). */
void tlp_tensions(const double *p, long n, const double *y, double *tension, long n_dir, const double *s,
                  const double *dp, double *d_tension)
{
    double J[TLP_NLEGS * (3 + TLP_NP)];
    for (long r = 0; r < n; r++) {
        const double *q = y + 6 * r;
        double *T = tension + TLP_NLEGS * r, *dT = d_tension + TLP_NLEGS * n_dir * r;
        tlp_model_tensions(q, p, T);
        if (n_dir <= 0) continue;
        tlp_model_tensions_qp(q, p, J);
        for (long l = 0; l < TLP_NLEGS; l++)
            for (long k = 0; k < n_dir; k++) {
                const double *J_l = J + (3 + TLP_NP) * l, *s_k = s + 6 * (n_dir * r + k), *dp_k = dp + TLP_NP * k;
                double v = 0.0;
                if (T[l] != 0.0) {
                    for (int a = 0; a < 3; a++) v += J_l[a] * s_k[a];
                    for (int a = 0; a < TLP_NP; a++) v += J_l[3 + a] * dp_k[a];
                }
                dT[l * n_dir + k] = v;
            }
    }
}

static int finite_n(const double *y, long n)
{
    for (long i = 0; i < n; i++) if (!isfinite(y[i])) return 0;
    return 1;
}

/* The caller's stop flag (Ctrl-C in the runtime), read through a volatile pointer at every step. */
static int stopped(const tlp_out *out)
{
    return out->stop && *out->stop;
}

static int runaway(const double *y)
{
    return fabs(y[2]) > TLP_RUNAWAY_PITCH;
}

/* Write output row k at (t, y): the state, its sensitivities, and with run->channels every channel. */
static void write_row(tlp_sea *s, const tlp_run *run, const tlp_out *out, long k, double t, const double *y)
{
    double f[TLP_NSTATE_MAX];
    memcpy(out->y + 6 * k, y, 6 * sizeof(double));
    if (s->n_sens) memcpy(out->sens + 6 * s->n_sens * k, y + s->n_state, sizeof(double) * (size_t)(6 * s->n_sens));
    if (run->channels) channel_row(s, t, y, out->chan + TLP_NCHAN * k, f);
}

/* The sum of the squared weighted errors e over values lo .. n - 1 (weights atol + rtol max(|y0|, |y1|)),
 * added to sum. */
static double err_sum(double sum, const double *e, const double *y0, const double *y1, double rtol, const double *atol,
                      long lo, long n)
{
    for (long i = lo; i < n; i++) {
        double sk = atol[i] + rtol * fmax(fabs(y0[i]), fabs(y1[i]));
        double r = e[i] / sk;
        sum += r * r;
    }
    return sum;
}

/* A step's error: the weighted RMS of all n values (the state's n_state, then with sensitivities
 * 6 per direction), and at least the state's own, so that directions whose errors are small do
 * not hold the state more loosely than a run without them (their RMS would dilute its errors by up
 * to sqrt(n / n_state)). */
static double err_norm(const double *e, const double *y0, const double *y1, double rtol, const double *atol,
                       long n_state, long n)
{
    const double state = err_sum(0.0, e, y0, y1, rtol, atol, 0, n_state);
    const double all = err_sum(state, e, y0, y1, rtol, atol, n_state, n);   /* the same sum, in the same order, as before */
    return sqrt(fmax(all / (double)n, state / (double)n_state));
}

static void fail(double *info, int status, double t, const double *y)
{
    info[TLP_INFO_STATUS] = status;
    info[TLP_INFO_T] = t;
    for (int i = 0; i < 6; i++) info[TLP_INFO_Y0 + i] = y[i];
}

/* A step's continuous extension: the state at t0 + th h, th in [0, 1] (Dormand-Prince's 4th-order
 * dense output, or linear between the ends for RK4). */
typedef struct {
    double t0, h, y0[TLP_NAUG_MAX], ydiff[TLP_NAUG_MAX], bspl[TLP_NAUG_MAX], r4[TLP_NAUG_MAX], r5[TLP_NAUG_MAX];
    long n;
    int linear;
} tlp_dense;

static void dense_at(const tlp_dense *d, double th, double *yk)
{
    double th1 = 1 - th;
    for (long i = 0; i < d->n; i++)
        yk[i] = d->linear ? d->y0[i] + th * d->ydiff[i]
                          : d->y0[i] + th * (d->ydiff[i] + th1 * (d->bspl[i] + th * (d->r4[i] + th1 * d->r5[i])));
}

/* Slack events: each leg's slack margin (generated: layer C's EA/L_u (l - L_u), model B's linear
 * tension) is watched at five points of every step of the continuous extension, so that a slack
 * shorter than a step is not missed, and each sign change is located by bisection to
 * run->event_tol. margin[] holds the margins at the step's start and is advanced to its end. */
#define TLP_EVENT_SAMPLES 4

static void record_event(tlp_out *out, long *n_events, double t, int leg, int kind)
{
    if (*n_events < out->n_event_cap) {
        double *ev = out->events + TLP_NEVENT * (*n_events);
        ev[TLP_EV_T] = t; ev[TLP_EV_LEG] = leg + 1; ev[TLP_EV_KIND] = kind;
    }
    (*n_events)++;
}

static void find_events(tlp_sea *s, const tlp_run *run, tlp_out *out, const tlp_dense *d, double *margin, long *n_events)
{
    double th_prev = 0.0, prev[TLP_NLEGS], now[TLP_NLEGS], yk[TLP_NAUG_MAX];
    memcpy(prev, margin, sizeof prev);
    for (int j = 1; j <= TLP_EVENT_SAMPLES; j++) {
        double th = (double)j / TLP_EVENT_SAMPLES;
        dense_at(d, th, yk);
        tlp_model_slack_margins(yk, s->p, now);
        for (int leg = 0; leg < TLP_NLEGS; leg++) {
            if ((prev[leg] < 0) == (now[leg] < 0)) continue;
            double a = th_prev, b = th, fa = prev[leg];   /* the sign changes in (a, b]: bisect */
            /* halving stops at the tolerance, or where (a, b) holds no other double (60 halvings of
             * the unit interval reach 1e-18 of the step; a tolerance below that would spin) */
            for (int k = 0; k < 60 && (b - a) * d->h > run->event_tol; k++) {
                double mid = 0.5 * (a + b), m[TLP_NLEGS];
                dense_at(d, mid, yk);
                tlp_model_slack_margins(yk, s->p, m);
                if ((m[leg] < 0) == (fa < 0)) { a = mid; fa = m[leg]; } else b = mid;
            }
            record_event(out, n_events, d->t0 + b * d->h, leg, now[leg] < 0 ? 1 : -1);
        }
        memcpy(prev, now, sizeof prev);
        th_prev = th;
    }
    memcpy(margin, prev, sizeof prev);
}

/* Dormand-Prince 5(4) coefficients (Hairer, Norsett, Wanner: dopri5) */
static const double C2 = 1.0 / 5, C3 = 3.0 / 10, C4 = 4.0 / 5, C5 = 8.0 / 9;
static const double A21 = 1.0 / 5;
static const double A31 = 3.0 / 40, A32 = 9.0 / 40;
static const double A41 = 44.0 / 45, A42 = -56.0 / 15, A43 = 32.0 / 9;
static const double A51 = 19372.0 / 6561, A52 = -25360.0 / 2187, A53 = 64448.0 / 6561, A54 = -212.0 / 729;
static const double A61 = 9017.0 / 3168, A62 = -355.0 / 33, A63 = 46732.0 / 5247, A64 = 49.0 / 176,
                    A65 = -5103.0 / 18656;
static const double A71 = 35.0 / 384, A73 = 500.0 / 1113, A74 = 125.0 / 192, A75 = -2187.0 / 6784,
                    A76 = 11.0 / 84;
static const double E1 = 71.0 / 57600, E3 = -71.0 / 16695, E4 = 71.0 / 1920, E5 = -17253.0 / 339200,
                    E6 = 22.0 / 525, E7 = -1.0 / 40;
static const double D1 = -12715105075.0 / 11282082432.0, D3 = 87487479700.0 / 32700410799.0,
                    D4 = -10690763975.0 / 1880347072.0, D5 = 701980252875.0 / 199316789632.0,
                    D6 = -1453857185.0 / 822651844.0, D7 = 69997945.0 / 29380423.0;

/* A whole run, t = 0 .. (n_out - 1) dt_out. TLP_METHOD_DOPRI5: Dormand-Prince 5(4) with error
 * control (rtol, atol[6]) and 4th-order dense output at the output times (MATLAB ode45's method);
 * TLP_METHOD_RK4: classical RK4 with n_sub steps per output step. Writes n_out rows of out->y (6)
 * and, when run->channels, out->chan (TLP_NCHAN); the slack events (find_events) into out->events.
 * out->info (TLP_NINFO): the status, the time and last finite state of a failure, and the counts.
 * Returns the status. */
int tlp_simulate(const tlp_run *run, tlp_out *out)
{
    tlp_sea s;
    if (!run || !out || !out->info) return TLP_STATUS_BAD_RUN;
    double *info = out->info;
    for (int i = 0; i < TLP_NINFO; i++) info[i] = 0.0;
    if (run->n_out < 1 || !(run->dt_out > 0) || !run->y0 || !run->atol || run->n_sub < 1 || run->max_steps < 0
        || !out->y || (run->channels && !out->chan) || out->n_event_cap < 0 || (out->n_event_cap && !out->events)
        || (run->n_sens > 0 && (!out->sens || !run->sens_y0 || !run->sens_atol))) {
        info[TLP_INFO_STATUS] = TLP_STATUS_BAD_RUN;
        return TLP_STATUS_BAD_RUN;
    }
    int opened = sea_open(&s, run);
    if (opened) { fail(info, opened, 0.0, run->y0); return opened; }
    const long n_out = run->n_out;
    const double dt_out = run->dt_out, rtol = run->rtol, h_max = run->h_max;
    /* the integrated vector: the body's 6 states, the radiation states, then the sensitivities (each
     * direction's 6, under error control with their own absolute tolerance) */
    const long N = s.n_state + 6 * s.n_sens, D = s.n_sens;
    double y[TLP_NAUG_MAX], y1[TLP_NAUG_MAX], yt[TLP_NAUG_MAX], k1[TLP_NAUG_MAX], k2[TLP_NAUG_MAX],
        k3[TLP_NAUG_MAX], k4[TLP_NAUG_MAX], k5[TLP_NAUG_MAX], k6[TLP_NAUG_MAX], k7[TLP_NAUG_MAX], acc[TLP_NACC],
        atol[TLP_NAUG_MAX];
    memcpy(atol, run->atol, sizeof(double) * (size_t)s.n_state);
    for (long i = s.n_state; i < N; i++) atol[i] = run->sens_atol[(i - s.n_state) % 6];
    long steps = 0, rejected = 0, k = 0, n_events = 0;
    double t = 0.0, t_end = (n_out - 1) * dt_out, margin[TLP_NLEGS];
    tlp_dense dense = {0};
    dense.n = N;
    memcpy(y, run->y0, sizeof(double) * (size_t)s.n_state);
    if (D) memcpy(y + s.n_state, run->sens_y0, sizeof(double) * (size_t)(6 * D));
    if (!finite_n(y, N)) { fail(info, TLP_STATUS_NONFINITE, t, y); goto done; }
    write_row(&s, run, out, k++, t, y);
    tlp_model_slack_margins(y, s.p, margin);
    for (int leg = 0; leg < TLP_NLEGS; leg++)
        if (margin[leg] < 0) record_event(out, &n_events, t, leg, 1);   /* slack from the start */

    if (run->method == TLP_METHOD_RK4) {
        double h = dt_out / (double)run->n_sub;
        for (; k < n_out; k++) {
            for (long j = 0; j < run->n_sub; j++) {
                double tj = (k - 1) * dt_out + j * h;
                rhs(&s, tj, y, k1, acc, NULL, NULL, D);
                for (long i = 0; i < N; i++) yt[i] = y[i] + 0.5 * h * k1[i];
                rhs(&s, tj + 0.5 * h, yt, k2, acc, NULL, NULL, D);
                for (long i = 0; i < N; i++) yt[i] = y[i] + 0.5 * h * k2[i];
                rhs(&s, tj + 0.5 * h, yt, k3, acc, NULL, NULL, D);
                for (long i = 0; i < N; i++) yt[i] = y[i] + h * k3[i];
                rhs(&s, tj + h, yt, k4, acc, NULL, NULL, D);
                for (long i = 0; i < N; i++) y1[i] = y[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
                steps++;
                if (stopped(out)) { fail(info, TLP_STATUS_INTERRUPTED, tj, y); goto done; }
                if (!finite_n(y1, N)) {
                    fail(info, TLP_STATUS_NONFINITE, tj + h, y);
                    goto done;
                }
                if (runaway(y1)) {
                    fail(info, TLP_STATUS_RUNAWAY, tj + h, y1);
                    goto done;
                }
                dense.t0 = tj; dense.h = h; dense.linear = 1;
                for (long i = 0; i < N; i++) { dense.y0[i] = y[i]; dense.ydiff[i] = y1[i] - y[i]; }
                find_events(&s, run, out, &dense, margin, &n_events);
                memcpy(y, y1, sizeof(double) * (size_t)N);
                if (out->progress) *out->progress = tj + h;
            }
            write_row(&s, run, out, k, k * dt_out, y);
        }
        goto done;
    }

    /* Dormand-Prince 5(4) */
    rhs(&s, t, y, k1, acc, NULL, NULL, D);
    double h;
    {   /* initial step (Hairer's hinit) */
        double d0 = 0, d1 = 0, d2 = 0;
        for (long i = 0; i < N; i++) {
            double sk = atol[i] + rtol * fabs(y[i]);
            d0 += (y[i] / sk) * (y[i] / sk);
            d1 += (k1[i] / sk) * (k1[i] / sk);
        }
        d0 = sqrt(d0 / (double)N); d1 = sqrt(d1 / (double)N);
        double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        h0 = fmin(h0, h_max);
        for (long i = 0; i < N; i++) yt[i] = y[i] + h0 * k1[i];
        rhs(&s, t + h0, yt, k2, acc, NULL, NULL, D);
        for (long i = 0; i < N; i++) {
            double sk = atol[i] + rtol * fabs(y[i]);
            double r = (k2[i] - k1[i]) / sk;
            d2 += r * r;
        }
        d2 = sqrt(d2 / (double)N) / h0;
        double dm = fmax(d1, d2);
        double h1 = dm <= 1e-15 ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / dm, 0.2);
        h = fmin(fmin(100 * h0, h1), h_max);
    }
    int last_rejected = 0;
    while (k < n_out) {
        if (stopped(out)) { fail(info, TLP_STATUS_INTERRUPTED, t, y); goto done; }
        if (steps >= run->max_steps) { fail(info, TLP_STATUS_MAX_STEPS, t, y); goto done; }
        if (h < 1e-12 * fmax(1.0, fabs(t))) { fail(info, TLP_STATUS_STEP_COLLAPSE, t, y); goto done; }
        if (t + h > t_end) h = fmax(t_end - t, 1e-12);
        for (long i = 0; i < N; i++) yt[i] = y[i] + h * A21 * k1[i];
        rhs(&s, t + C2 * h, yt, k2, acc, NULL, NULL, D);
        for (long i = 0; i < N; i++) yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        rhs(&s, t + C3 * h, yt, k3, acc, NULL, NULL, D);
        for (long i = 0; i < N; i++) yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        rhs(&s, t + C4 * h, yt, k4, acc, NULL, NULL, D);
        for (long i = 0; i < N; i++) yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        rhs(&s, t + C5 * h, yt, k5, acc, NULL, NULL, D);
        for (long i = 0; i < N; i++)
            yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        rhs(&s, t + h, yt, k6, acc, NULL, NULL, D);
        for (long i = 0; i < N; i++)
            y1[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        rhs(&s, t + h, y1, k7, acc, NULL, NULL, D);
        steps++;
        double e[TLP_NAUG_MAX];
        for (long i = 0; i < N; i++)
            e[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        double err = err_norm(e, y, y1, rtol, atol, s.n_state, N);
        if (!isfinite(err)) {           /* a non-finite trial: shrink hard, give up if it persists */
            if (!finite_n(y1, N) && h < 1e-9 * fmax(1.0, fabs(t))) { fail(info, TLP_STATUS_NONFINITE, t, y); goto done; }
            h *= 0.1; rejected++; last_rejected = 1;
            continue;
        }
        double fac = 0.9 * pow(fmax(err, 1e-10), -0.2);
        if (err > 1.0) {
            h *= fmax(0.2, fac);
            rejected++; last_rejected = 1;
            continue;
        }
        /* accepted: its continuous extension, the slack events in it, and the output rows in (t, t + h] */
        double t1 = t + h;
        dense.t0 = t; dense.h = h; dense.linear = 0;
        for (long i = 0; i < N; i++) {
            dense.y0[i] = y[i];
            dense.ydiff[i] = y1[i] - y[i];
            dense.bspl[i] = h * k1[i] - dense.ydiff[i];
            dense.r4[i] = dense.ydiff[i] - h * k7[i] - dense.bspl[i];
            dense.r5[i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        find_events(&s, run, out, &dense, margin, &n_events);
        while (k < n_out && k * dt_out <= t1 + 1e-12 * fmax(1.0, t1)) {
            double yk[TLP_NAUG_MAX];
            dense_at(&dense, (k * dt_out - t) / h, yk);
            write_row(&s, run, out, k, k * dt_out, yk);
            k++;
        }
        t = t1;
        memcpy(y, y1, sizeof(double) * (size_t)N);
        memcpy(k1, k7, sizeof(double) * (size_t)N);
        if (out->progress) *out->progress = t;
        if (runaway(y)) { fail(info, TLP_STATUS_RUNAWAY, t, y); goto done; }
        fac = fmin(10.0, fac);
        if (last_rejected) fac = fmin(1.0, fac);
        h = fmin(h * fac, h_max);
        last_rejected = 0;
    }
done:
    sea_close(&s);
    info[TLP_INFO_N_RHS] = (double)s.n_rhs;
    info[TLP_INFO_N_STEPS] = (double)steps;
    info[TLP_INFO_N_REJECTED] = (double)rejected;
    info[TLP_INFO_N_WRITTEN] = (double)k;
    info[TLP_INFO_N_EVENTS] = (double)n_events;
    info[TLP_INFO_N_OFFGRID] = (double)s.n_offgrid;
    return (int)info[TLP_INFO_STATUS];
}
