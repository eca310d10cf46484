/* tlpgen driver: the right-hand side of Eq. 44 from the generated model pieces, and a whole
 * simulation in one call (Dormand-Prince 5(4) with dense output, or classical RK4).
 *
 * Hand-written; the physics is all in the generated functions of tlp_b.h (one backend per
 * library). The wave field at the wet points is a loop over the sea's components, each a
 * generated loop over all wet points, so a regular wave (1 component) and an irregular sea
 * (hundreds) use the same compiled code. Everything is on the stack, in the caller's buffers or
 * in one heap block per call (the sea's per-component workspace): calls are reentrant, and
 * since ctypes releases the GIL, several runs can go in parallel threads.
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
#include "tlp_b.h"
/* The generated backend is compiled in this translation unit so that its small kernels inline. */
#include TLP_BACKEND_SOURCE

#define TLP_OK 0
#define TLP_NONFINITE 1
#define TLP_STEP_COLLAPSE 2
#define TLP_MAX_STEPS 3
#define TLP_RUNAWAY 4        /* |pitch| > 1 rad: far outside a TLP's range (the probe divides by cos x5) */
#define TLP_NOMEM 5          /* no memory for the sea's per-component workspace */
#define TLP_NINFO 12   /* status, t, y(6), n_rhs, n_steps, n_rejected, n_written */

typedef struct {
    const double *p;       /* parameters, TLP_NP */
    long n_comp;           /* wave components */
    const double *comps;   /* n_comp x TLP_NWAVE: amplitude m, omega rad/s, k 1/m, phase rad */
    long n_wind;           /* turbulence samples (0: none) */
    double wind_dt;        /* s between samples */
    const double *wind;    /* u'(t) m/s at t = i wind_dt */
    long n_rhs;            /* evaluations, counted */
    double *aux;           /* n_comp x 3 depth constants, set once per run */
    double *phase;         /* n_comp x 2 x TLP_NWET: cos, sin of each phase at the wet points, per rhs */
    double body[TLP_NBODY * TLP_NWET];      /* the wet points in the body frame, set once per run */
    double tower[TLP_NTFIELD * TLP_NTOWER];  /* the tower's drag points, set once per run */
} tlp_sea;

/* A run's sea: the per-run tables, and the per-component workspace on the heap (an irregular
 * sea's thousands of components would not fit a thread's stack). TLP_NOMEM if it cannot be had;
 * sea_close frees it. */
static int sea_open(tlp_sea *s, const double *p, long n_comp, const double *comps, long n_wind, double wind_dt,
                    const double *wind)
{
    long n = n_comp > 0 ? n_comp : 1;
    *s = (tlp_sea){p, n_comp, comps, n_wind, wind_dt, wind, 0, NULL, NULL, {0.0}, {0.0}};
    s->aux = malloc(sizeof(double) * (size_t)n * (3 + 2 * TLP_NWET));
    if (!s->aux) return TLP_NOMEM;
    s->phase = s->aux + 3 * n;
    tlp_b_body_points(p, s->body);
    tlp_b_tower_points(p, s->tower);
    for (long c = 0; c < n_comp; c++) tlp_b_constants(comps + TLP_NWAVE * c, p, s->aux + 3 * c);
    return TLP_OK;
}

static void sea_close(tlp_sea *s)
{
    free(s->aux);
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

/* The per-point arguments of the generated point loops: the wet points' body-frame fields
 * (body, TLP_NBODY x TLP_NWET); the tower points' (tower, TLP_NTFIELD x TLP_NTOWER); and, for
 * the wet points from i0 on, their fields (pts, TLP_NFIELD x TLP_NWET) and kinematics (kin,
 * TLP_NKIN x TLP_NWET). */
#define TLP_BODY_ARGS(body)                                                                       \
    (body) + 0 * TLP_NWET, (body) + 1 * TLP_NWET, (body) + 2 * TLP_NWET, (body) + 3 * TLP_NWET,   \
    (body) + 4 * TLP_NWET, (body) + 5 * TLP_NWET, (body) + 6 * TLP_NWET, (body) + 7 * TLP_NWET,   \
    (body) + 8 * TLP_NWET, (body) + 9 * TLP_NWET
#define TLP_TOWER_ARGS(tower) (tower), (tower) + TLP_NTOWER
#define TLP_POINT_ARGS(pts, kin, i0)                                                              \
    (pts) + 0 * TLP_NWET + (i0), (pts) + 1 * TLP_NWET + (i0), (pts) + 2 * TLP_NWET + (i0),        \
    (pts) + 3 * TLP_NWET + (i0), (pts) + 4 * TLP_NWET + (i0), (pts) + 5 * TLP_NWET + (i0),        \
    (pts) + 6 * TLP_NWET + (i0), (pts) + 7 * TLP_NWET + (i0), (pts) + 8 * TLP_NWET + (i0),        \
    (pts) + 9 * TLP_NWET + (i0), (kin) + 0 * TLP_NWET + (i0), (kin) + 1 * TLP_NWET + (i0),        \
    (kin) + 2 * TLP_NWET + (i0), (kin) + 3 * TLP_NWET + (i0), (kin) + 4 * TLP_NWET + (i0)
#if TLP_NFIELD != 10 || TLP_NKIN != 5 || TLP_NBODY != 10 || TLP_NTFIELD != 2
#error "the TLP_*_ARGS lists do not match the generated header's field counts: update them"
#endif

/* f = (q', q'') at (t, y); acc (TLP_NACC) and eta_c receive the loads and the free surface. */
static void rhs(tlp_sea *s, double t, const double *y, double *f, double *acc, double *eta_c_out)
{
    double tr[2] = {t, 0.0}, trig[2], x_c, eta_c = 0.0, l_w, u = turbulence_at(s, t);
    double pts[TLP_NFIELD * TLP_NWET], eta[TLP_NWET] = {0.0}, kin[TLP_NKIN * TLP_NWET] = {0.0};
    double wave[6] = {0.0}, wind[3] = {0.0};   /* the point loops add their sums to these */
    const double *x = pts, *z = pts + TLP_NWET;
    tlp_b_ramp(&t, s->p, tr + 1);
    tlp_b_pitch_trig(y, trig);   /* cos x5, sin x5 for all the pieces below */
    tlp_b_probe(y, trig, s->p, &x_c);
    for (long c = 0; c < s->n_comp; c++) tlp_b_surface(s->comps + TLP_NWAVE * c, tr, 1, &x_c, &eta_c);
    tlp_b_wetted_length(y, trig, &eta_c, s->p, &l_w);
    tlp_b_pose(y, trig, y + 3, &l_w, s->p, TLP_NWET, TLP_BODY_ARGS(s->body), pts);
    /* the phases and the local elevation at every point first: the kinematics are stretched with it */
    for (long c = 0; c < s->n_comp; c++) {
        double *ph = s->phase + 2 * TLP_NWET * c;
        tlp_b_phases(s->comps + TLP_NWAVE * c, tr, TLP_NWET, x, ph);
        tlp_b_elevations(s->comps + TLP_NWAVE * c, tr, TLP_NWET, ph, eta);
    }
    for (long c = 0; c < s->n_comp; c++) {
        const double *ph = s->phase + 2 * TLP_NWET * c;
        tlp_b_field(s->comps + TLP_NWAVE * c, s->aux + 3 * c, tr, s->p, TLP_NWET, z, eta, ph, ph + TLP_NWET, kin);
    }
    tlp_b_line_loads(y, s->p, TLP_NLINE, TLP_POINT_ARGS(pts, kin, 0), wave);
    tlp_b_keel_loads(y, s->p, TLP_NWET - TLP_NLINE, TLP_POINT_ARGS(pts, kin, TLP_NLINE), wave);
    tlp_b_wind_loads(y, trig, y + 3, &u, s->p, TLP_NTOWER, TLP_TOWER_ARGS(s->tower), wind);
    tlp_b_accelerations(y, trig, y + 3, &eta_c, wave, wind, s->p, acc);
    f[0] = y[3]; f[1] = y[4]; f[2] = y[5];
    f[3] = acc[0]; f[4] = acc[1]; f[5] = acc[2];
    if (eta_c_out) *eta_c_out = eta_c;
    s->n_rhs++;
}

/* One right-hand side from Python: f (6), loads (TLP_NACC + 1: the loads, then eta_c). */
int tlp_rhs(const double *p, long n_comp, const double *comps, long n_wind, double wind_dt,
            const double *wind, double t, const double *y, double *f, double *loads)
{
    tlp_sea s;
    if (sea_open(&s, p, n_comp, comps, n_wind, wind_dt, wind)) return TLP_NOMEM;
    rhs(&s, t, y, f, loads, loads + TLP_NACC);
    sea_close(&s);
    return TLP_OK;
}

/* Many right-hand sides at once (benchmarks, solve_ivp with vectorized=True): y, f are n x 6. */
int tlp_rhs_many(const double *p, long n_comp, const double *comps, long n_wind, double wind_dt,
                 const double *wind, long n, const double *t, const double *y, double *f)
{
    tlp_sea s;
    if (sea_open(&s, p, n_comp, comps, n_wind, wind_dt, wind)) return TLP_NOMEM;
    double acc[TLP_NACC];
    for (long i = 0; i < n; i++) rhs(&s, t[i], y + 6 * i, f + 6 * i, acc, NULL);
    sea_close(&s);
    return TLP_OK;
}

static int finite6(const double *y)
{
    for (int i = 0; i < 6; i++) if (!isfinite(y[i])) return 0;
    return 1;
}

static int runaway(const double *y)
{
    return fabs(y[2]) > 1.0;
}

/* A run's output buffers (n_out rows each). channels 0: the states only (the others untouched). */
typedef struct {
    double *y, *acc, *eta, *tension, *wind;   /* 6, TLP_NACC, 1, 4 legs, 1 per row */
    int channels;
} tlp_out;

/* Write output row k at (t, y): state, and with the channels q'', loads, eta_c, leg tensions,
 * turbulence. */
static void write_row(tlp_sea *s, const tlp_out *o, long k, double t, const double *y)
{
    double f[6];
    memcpy(o->y + 6 * k, y, 6 * sizeof(double));
    if (!o->channels) return;
    rhs(s, t, y, f, o->acc + TLP_NACC * k, o->eta + k);
    tlp_b_tensions(y, s->p, o->tension + 4 * k);
    o->wind[k] = turbulence_at(s, t);
}

static double err_norm(const double *e, const double *y0, const double *y1, double rtol, const double *atol)
{
    double sum = 0.0;
    for (int i = 0; i < 6; i++) {
        double sk = atol[i] + rtol * fmax(fabs(y0[i]), fabs(y1[i]));
        double r = e[i] / sk;
        sum += r * r;
    }
    return sqrt(sum / 6.0);
}

static void fail(double *info, int status, double t, const double *y)
{
    info[0] = status;
    info[1] = t;
    for (int i = 0; i < 6; i++) info[2 + i] = y[i];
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

/* A whole run, t = 0 .. (n_out - 1) dt_out. method 0: Dormand-Prince 5(4) with error control
 * (rtol, atol[6]) and 4th-order dense output at the output times (MATLAB ode45's method);
 * method 1: classical RK4 with n_sub steps per output step. Outputs are n_out rows of
 * out_y (6) and, when channels is 1, out_acc (TLP_NACC), out_eta (1), out_tension (4 legs),
 * out_wind (1); channels 0 keeps the states only (what an ODE solver returns) and leaves the
 * other buffers untouched. info: status, t and last finite state at a failure, n_rhs, n_steps,
 * n_rejected, n_written. */
int tlp_simulate(const double *p, long n_comp, const double *comps, long n_wind, double wind_dt,
                 const double *wind, const double *y0, long n_out, double dt_out, int method,
                 double rtol, const double *atol, double h_max, long n_sub, long max_steps, int channels,
                 double *out_y, double *out_acc, double *out_eta, double *out_tension, double *out_wind,
                 double *info)
{
    tlp_sea s;
    for (int i = 0; i < TLP_NINFO; i++) info[i] = 0.0;
    if (sea_open(&s, p, n_comp, comps, n_wind, wind_dt, wind)) { fail(info, TLP_NOMEM, 0.0, y0); return TLP_NOMEM; }
    const tlp_out o = {out_y, out_acc, out_eta, out_tension, out_wind, channels};
    double y[6], y1[6], yt[6], k1[6], k2[6], k3[6], k4[6], k5[6], k6[6], k7[6], acc[TLP_NACC];
    long steps = 0, rejected = 0, k = 0;
    double t = 0.0, t_end = (n_out - 1) * dt_out;
    memcpy(y, y0, sizeof y);
    if (!finite6(y)) { fail(info, TLP_NONFINITE, t, y); goto done; }
    write_row(&s, &o, k++, t, y);

    if (method == 1) {
        double h = dt_out / (double)n_sub;
        for (; k < n_out; k++) {
            for (long j = 0; j < n_sub; j++) {
                double tj = (k - 1) * dt_out + j * h;
                rhs(&s, tj, y, k1, acc, NULL);
                for (int i = 0; i < 6; i++) yt[i] = y[i] + 0.5 * h * k1[i];
                rhs(&s, tj + 0.5 * h, yt, k2, acc, NULL);
                for (int i = 0; i < 6; i++) yt[i] = y[i] + 0.5 * h * k2[i];
                rhs(&s, tj + 0.5 * h, yt, k3, acc, NULL);
                for (int i = 0; i < 6; i++) yt[i] = y[i] + h * k3[i];
                rhs(&s, tj + h, yt, k4, acc, NULL);
                for (int i = 0; i < 6; i++) y1[i] = y[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
                steps++;
                if (!finite6(y1)) {
                    fail(info, TLP_NONFINITE, tj + h, y);
                    goto done;
                }
                if (runaway(y1)) {
                    fail(info, TLP_RUNAWAY, tj + h, y1);
                    goto done;
                }
                memcpy(y, y1, sizeof y);
            }
            write_row(&s, &o, k, k * dt_out, y);
        }
        goto done;
    }

    /* Dormand-Prince 5(4) */
    rhs(&s, t, y, k1, acc, NULL);
    double h;
    {   /* initial step (Hairer's hinit) */
        double d0 = 0, d1 = 0, d2 = 0;
        for (int i = 0; i < 6; i++) {
            double sk = atol[i] + rtol * fabs(y[i]);
            d0 += (y[i] / sk) * (y[i] / sk);
            d1 += (k1[i] / sk) * (k1[i] / sk);
        }
        d0 = sqrt(d0 / 6); d1 = sqrt(d1 / 6);
        double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        h0 = fmin(h0, h_max);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + h0 * k1[i];
        rhs(&s, t + h0, yt, k2, acc, NULL);
        for (int i = 0; i < 6; i++) {
            double sk = atol[i] + rtol * fabs(y[i]);
            double r = (k2[i] - k1[i]) / sk;
            d2 += r * r;
        }
        d2 = sqrt(d2 / 6) / h0;
        double dm = fmax(d1, d2);
        double h1 = dm <= 1e-15 ? fmax(1e-6, h0 * 1e-3) : pow(0.01 / dm, 0.2);
        h = fmin(fmin(100 * h0, h1), h_max);
    }
    int last_rejected = 0;
    while (k < n_out) {
        if (steps >= max_steps) { fail(info, TLP_MAX_STEPS, t, y); goto done; }
        if (h < 1e-12 * fmax(1.0, fabs(t))) { fail(info, TLP_STEP_COLLAPSE, t, y); goto done; }
        if (t + h > t_end) h = fmax(t_end - t, 1e-12);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + h * A21 * k1[i];
        rhs(&s, t + C2 * h, yt, k2, acc, NULL);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        rhs(&s, t + C3 * h, yt, k3, acc, NULL);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        rhs(&s, t + C4 * h, yt, k4, acc, NULL);
        for (int i = 0; i < 6; i++) yt[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        rhs(&s, t + C5 * h, yt, k5, acc, NULL);
        for (int i = 0; i < 6; i++)
            yt[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        rhs(&s, t + h, yt, k6, acc, NULL);
        for (int i = 0; i < 6; i++)
            y1[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        rhs(&s, t + h, y1, k7, acc, NULL);
        steps++;
        double e[6];
        for (int i = 0; i < 6; i++)
            e[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        double err = err_norm(e, y, y1, rtol, atol);
        if (!isfinite(err)) {           /* a non-finite trial: shrink hard, give up if it persists */
            if (!finite6(y1) && h < 1e-9 * fmax(1.0, fabs(t))) { fail(info, TLP_NONFINITE, t, y); goto done; }
            h *= 0.1; rejected++; last_rejected = 1;
            continue;
        }
        double fac = 0.9 * pow(fmax(err, 1e-10), -0.2);
        if (err > 1.0) {
            h *= fmax(0.2, fac);
            rejected++; last_rejected = 1;
            continue;
        }
        /* accepted: dense output at every output time in (t, t + h] */
        double t1 = t + h;
        while (k < n_out && k * dt_out <= t1 + 1e-12 * fmax(1.0, t1)) {
            double th = (k * dt_out - t) / h, th1 = 1 - th, yk[6];
            for (int i = 0; i < 6; i++) {
                double ydiff = y1[i] - y[i];
                double bspl = h * k1[i] - ydiff;
                double r4 = ydiff - h * k7[i] - bspl;
                double r5 = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
                yk[i] = y[i] + th * (ydiff + th1 * (bspl + th * (r4 + th1 * r5)));
            }
            write_row(&s, &o, k, k * dt_out, yk);
            k++;
        }
        t = t1;
        memcpy(y, y1, sizeof y);
        memcpy(k1, k7, sizeof k1);
        if (runaway(y)) { fail(info, TLP_RUNAWAY, t, y); goto done; }
        fac = fmin(10.0, fac);
        if (last_rejected) fac = fmin(1.0, fac);
        h = fmin(h * fac, h_max);
        last_rejected = 0;
    }
done:
    sea_close(&s);
    info[8] = (double)s.n_rhs;
    info[9] = (double)steps;
    info[10] = (double)rejected;
    info[11] = (double)k;
    return (int)info[0];
}
