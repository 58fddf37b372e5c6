"""The C driver appended to the fast kernel's generated code (a template for ``%`` formatting).

It loops over points (evaluation) and runs one KKT system's Newton iteration per point (the
equations of :mod:`~mltd_opt.analysis.cornering.fast`), calling the row groups CasADi generated
(:func:`~mltd_opt.analysis.cornering.fast_kernel._kernel_functions`). Placeholders: ``nc``,
``nout``, ``off_f``, ``np``, ``nb``, ``w``, ``iw``, ``arg``, ``res``, ``full``, ``light``.
"""

__all__ = ["DRIVER"]

#: The driver's C source template.
DRIVER = r"""
#include <math.h>
#define NC %(nc)d
#define NOUT %(nout)d
#define OFF_F %(off_f)d
#define NP %(np)d

/* the generated functions' work arrays: one per exported call (on its stack), so calls in
   parallel threads share no mutable state */
typedef struct { casadi_real w[%(w)d + 1]; casadi_int iw[%(iw)d + 1]; } work_t;
#define NB %(nb)d
typedef int (*row_fn)(const casadi_real**, casadi_real**, casadi_int*, casadi_real*, int);
/* the base rows together (row b at 6 b: c, c_a, c_z, c_aa, c_az, c_zz; then the objective's
   six at 6 NB), and per machine-limit row j its six then the objective's six (at
   ROW_FULL[j - NB]); with and without Hessians */
static row_fn const ROW_FULL[NC - NB + 1] = {%(full)s};
static row_fn const ROW_LIGHT[NC - NB + 1] = {%(light)s};

/* one point's outputs; without second derivatives (zeros there) unless "second" */
static int eval1(work_t* wk, const double* xr, const double* p, double* o, int second) {
  const casadi_real* arg[%(arg)d + 1]; casadi_real* res[%(res)d + 1];
  arg[0] = xr; arg[1] = p; res[0] = o;
  if (second) return mltd_corner_fast(arg, res, wk->iw, wk->w, 0);
  return mltd_corner_fast_light(arg, res, wk->iw, wk->w, 0);
}

int mltd_corner_fast_many(long n, const double* xr, const double* p, double* out, int second) {
  long i;
  work_t wk;
  for (i = 0; i < n; ++i)
    if (eval1(&wk, xr + 2 * i, p + NP * i, out + NOUT * i, second)) return 1;
  return 0;
}

static int call(work_t* wk, row_fn fn, const double* xr, const double* p, double* o) {
  const casadi_real* arg[%(arg)d + 1]; casadi_real* res[%(res)d + 1];
  arg[0] = xr; arg[1] = p; res[0] = o;
  return fn(arg, res, wk->iw, wk->w, 0);
}

/* row j's six values into o6 and the objective's into of; "base" caches the base rows'
   evaluation at this iterate (*have_base) */
static int eval_row(work_t* wk, int j, const double* xr, const double* p, int second,
                    double* base, int* have_base, double* o6, double* of) {
  int k;
  double lim[12];
  if (j < NB) {
    if (!*have_base) {
      if (call(wk, second ? mltd_corner_base : mltd_corner_base_light, xr, p, base)) return 1;
      *have_base = 1;
    }
    for (k = 0; k < 6; ++k) { o6[k] = base[6 * j + k]; of[k] = base[6 * NB + k]; }
    return 0;
  }
  if (call(wk, (second ? ROW_FULL : ROW_LIGHT)[j - NB], xr, p, lim)) return 1;
  for (k = 0; k < 6; ++k) { o6[k] = lim[k]; of[k] = lim[6 + k]; }
  return 0;
}

/* the base rows' values and first derivatives at n points (6 NB + 6 outputs each) */
int mltd_corner_base_many(long n, const double* xr, const double* p, double* out) {
  long i;
  work_t wk;
  for (i = 0; i < n; ++i)
    if (call(&wk, mltd_corner_base_light, xr + 2 * i, p + NP * i, out + (6 * NB + 6) * i)) return 1;
  return 0;
}

/* every row's value, the circles' arguments and f (no derivatives) */
static int eval_values(work_t* wk, const double* xr, const double* p, double* v) {
  return call(wk, mltd_corner_values, xr, p, v);
}

/* one KKT equation from its row's outputs o (and the objective's of): 0 row at its bound,
   1 stationarity of the row alone (grad f parallel to grad c), 2/3 zeta at lo/hi */
static void equation(const double* o, const double* of, int kind, double z, double lo,
                     double hi, double* r, double* ga, double* gz) {
  if (kind == 0) { *r = o[0]; *ga = o[1]; *gz = o[2]; return; }
  if (kind == 1) {
    double ca = o[1], cz = o[2], haa = o[3], haz = o[4], hzz = o[5];
    double fa = of[1], fz = of[2], faa = of[3], faz = of[4], fzz = of[5];
    *r = fa * cz - fz * ca;
    *ga = faa * cz + fa * haz - faz * ca - fz * haa;
    *gz = faz * cz + fa * hzz - fzz * ca - fz * haz;
    return;
  }
  *r = z - (kind == 2 ? lo : hi); *ga = 0.0; *gz = 1.0;
}

/* Newton per point on two equations spec[4i..4i+3] = (kind1, row1, kind2, row2); az holds
   the start and returns the last good iterate, conv the number of iterations, > 0 where
   the step or the residual vanished, < 0 where not. Each iteration evaluates only the
   equations' rows and the objective; out gets, at the last good iterate, every row's value,
   the circles' arguments and f (from one evaluation without derivatives), and the
   derivatives of the equations' rows and of f (NaN for the other rows' derivatives). A step
   leaving the rows' domain (NaN) or reaching a_y <= 0 is halved back from the last good
   iterate; one leaving zeta in [lo - 1, hi + 1] or a_y above a_max ends the iteration. */
int mltd_corner_fast_newton(long n, const double* p, const int* spec, const double* lohi,
                            double* az, double* out, int* conv, int max_iter,
                            double a_max) {
  long i; int it, k;
  work_t wk;
  double o1[6], o2[6], of[6], g1[6], g2[6], gf[6], vals[NC + 3], base[6 * NB + 6];
  for (i = 0; i < n; ++i) {
    double a = az[2 * i], z = az[2 * i + 1], ag = NAN, zg = NAN, sa = 0.0, sz = 0.0;
    double lo = lohi[2 * i], hi = lohi[2 * i + 1];
    const int* s = spec + 4 * i;
    const double* pi = p + NP * i;
    double* oi = out + NOUT * i;
    int second = s[0] == 1 || s[2] == 1, two_rows = s[2] <= 1 && s[3] != s[1];
    conv[i] = 0;
    for (k = 0; k < NOUT; ++k) oi[k] = NAN;
    for (it = 0; it < max_iter; ++it) {
      double xr[2] = {a, z}, r1, g1a, g1z, r2, g2a, g2z, det, da, dz, res, sc;
      int have_base = 0;
      if (eval_row(&wk, s[1], xr, pi, second, base, &have_base, o1, of)) return 1;
      if (two_rows) {
        if (eval_row(&wk, s[3], xr, pi, second, base, &have_base, o2, of)) return 1;
      } else for (k = 0; k < 6; ++k) o2[k] = o1[k];
      equation(o1, of, s[0], z, lo, hi, &r1, &g1a, &g1z);
      equation(o2, of, s[2], z, lo, hi, &r2, &g2a, &g2z);
      if (!(isfinite(r1) && isfinite(r2) && isfinite(g1a + g1z + g2a + g2z))) {
        if (isnan(ag) || (fabs(sa) < 1e-6 * (1.0 + ag) && fabs(sz) < 1e-9)) break;
        sa *= 0.5; sz *= 0.5; a = ag + sa; z = zg + sz;
        continue;
      }
      for (k = 0; k < 6; ++k) { g1[k] = o1[k]; g2[k] = o2[k]; gf[k] = of[k]; }
      ag = a; zg = z;
      det = g1a * g2z - g1z * g2a;
      da = -(r1 * g2z - r2 * g1z) / det;
      dz = -(g1a * r2 - g2a * r1) / det;
      res = fmax(fabs(r1), fabs(r2));
      if (res < 1e-14 || (fabs(da) < 1e-12 * (1.0 + fabs(a)) && fabs(dz) < 1e-12)) {
        conv[i] = it + 1; break;
      }
      if (!(isfinite(da) && isfinite(dz))) break;
      sc = fmin(1.0, fmin(fmax(2.0, a) / (fabs(da) + 1e-300), 0.25 / (fabs(dz) + 1e-300)));
      sa = sc * da; sz = sc * dz;
      if (a + sa <= 0.0) { /* towards a_y = 0: a tenth of the way left at most */
        if (a < 1e-6) break; /* no root with a_y > 0 in reach */
        sc = 0.9 * a / -sa; sa *= sc; sz *= sc;
      }
      a += sa; z += sz;
      if (z < lo - 1.0 || z > hi + 1.0 || a > a_max) break; /* no root in reach */
    }
    if (!conv[i]) conv[i] = -(it + 1);
    az[2 * i] = ag; az[2 * i + 1] = zg;
    if (isnan(ag)) continue;
    {
      double xr[2] = {ag, zg};
      if (eval_values(&wk, xr, pi, vals)) return 1;
      for (k = 0; k < NC; ++k) oi[k] = vals[k];
      oi[OFF_F - 2] = vals[NC]; oi[OFF_F - 1] = vals[NC + 1];
      for (k = 0; k < 6; ++k) oi[OFF_F + k] = gf[k];
      oi[OFF_F] = vals[NC + 2];
      oi[NC + s[1]] = g1[1]; oi[2 * NC + s[1]] = g1[2];
      if (s[2] <= 1) { oi[NC + s[3]] = g2[1]; oi[2 * NC + s[3]] = g2[2]; }
    }
  }
  return 0;
}
"""
