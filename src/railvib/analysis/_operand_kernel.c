/* The small-matrix stage of the modal frequency response, compiled.

   railvib.analysis.compiled_operands calls these four functions around the LAPACK calls of a first
   modal FRF on a system with a diagonal mass matrix; each replaces a dozen to thirty numpy calls on
   matrices of a few dozen rows, whose overhead, not their arithmetic, was most of that stage. The
   formulas, and the order of their operations, are those of the numpy path they stand in for:

     observed      railvib.analysis.frequency_response._observed_part
     lumped        railvib.analysis.first_order.part_arrays and lumped, up to the balancing
     check_stack   railvib.analysis.modal_check.check_matrices
     operands      the modal factors of frequency_response._modal_operands,
                   modal_check.check_scale and modal_sum.weights

   Every array comes in through the buffer protocol, C-contiguous, with its size checked against the
   dimensions given: a wrong size is a ValueError, never a read or write outside the buffer. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAX_SIZE ((Py_ssize_t)1 << 16) /* any dimension: products of three stay far inside Py_ssize_t */

typedef struct {
    Py_buffer view;
    int held;
} Buf;

/* The format numpy exports: 'd' float64, 'i' int64 ("l" or "q"), 'z' complex128 ("Zd"). */
static int format_ok(const Py_buffer *v, char kind)
{
    const char *f = v->format ? v->format : "B";
    if (*f == '<' || *f == '=' || *f == '@')
        f++;
    switch (kind) {
    case 'd':
        return v->itemsize == 8 && strcmp(f, "d") == 0;
    case 'i':
        return v->itemsize == 8 && (strcmp(f, "l") == 0 || strcmp(f, "q") == 0);
    default:
        return v->itemsize == 16 && strcmp(f, "Zd") == 0;
    }
}

/* Takes a C-contiguous buffer of `count` items of `kind` (writable when asked); count < 0: any number. */
static int take(PyObject *obj, Buf *b, Py_ssize_t count, char kind, int writable, const char *name)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &b->view, flags) < 0)
        return -1;
    b->held = 1;
    if (!format_ok(&b->view, kind) || (count >= 0 && b->view.len != count * b->view.itemsize)) {
        PyErr_Format(PyExc_ValueError, "%s: expected %zd items of %s, got %zd bytes of format %s", name, count,
                     kind == 'd' ? "float64" : kind == 'i' ? "int64" : "complex128", b->view.len,
                     b->view.format ? b->view.format : "B");
        return -1;
    }
    return 0;
}

static void release(Buf *bufs, int n)
{
    for (int i = 0; i < n; i++)
        if (bufs[i].held) {
            PyBuffer_Release(&bufs[i].view);
            bufs[i].held = 0;
        }
}

static int sizes(PyObject *const *args, int n, Py_ssize_t *out)
{
    for (int i = 0; i < n; i++) {
        out[i] = PyNumber_AsSsize_t(args[i], PyExc_OverflowError);
        if (out[i] == -1 && PyErr_Occurred())
            return -1;
        if (out[i] < 0 || out[i] > MAX_SIZE) {
            PyErr_SetString(PyExc_ValueError, "sizes must be >= 0 and <= 2**16");
            return -1;
        }
    }
    return 0;
}

#define D(b) ((double *)(b).view.buf)
#define I64(b) ((int64_t *)(b).view.buf)

static int indices_in_range(const int64_t *idx, Py_ssize_t count, Py_ssize_t bound, const char *name)
{
    for (Py_ssize_t i = 0; i < count; i++)
        if (idx[i] < 0 || idx[i] >= bound) {
            PyErr_Format(PyExc_ValueError, "%s: index %lld outside 0..%zd", name, (long long)idx[i], bound - 1);
            return -1;
        }
    return 0;
}

/* Takes an int64 index buffer of at most MAX_SIZE entries, each in 0..bound-1; its length in `count`. */
static int take_indices(PyObject *obj, Buf *b, Py_ssize_t bound, const char *name, Py_ssize_t *count)
{
    if (take(obj, b, -1, 'i', 0, name) < 0)
        return -1;
    *count = b->view.len / 8;
    if (*count > MAX_SIZE) {
        PyErr_Format(PyExc_ValueError, "%s: at most 2**16 indices", name);
        return -1;
    }
    return indices_in_range(I64(*b), *count, bound, name);
}

/* np.maximum's rule: NaN wins. */
static inline double nanmax(double a, double b)
{
    if (isnan(a))
        return a;
    if (isnan(b))
        return b;
    return a > b ? a : b;
}

/* observed(n, nb, p, m, c, k, b0, b1, sd, sv, sa, cols, keep) -> kept

   The DOFs in a connected part of the M, C, K coupling graph that holds both a DOF the input columns
   `cols` load (B0, B1) and one the outputs read (Sd, Sv, Sa): written ascending into `keep` (n), their
   number returned. A non-zero entry links (NaN included, as `!= 0` has it). */
static PyObject *observed(PyObject *Py_UNUSED(self), PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 13) {
        PyErr_SetString(PyExc_TypeError, "observed: 13 arguments");
        return NULL;
    }
    Py_ssize_t dim[3];
    if (sizes(args, 3, dim) < 0)
        return NULL;
    Py_ssize_t n = dim[0], nb = dim[1], p = dim[2];
    Buf b[10];
    memset(b, 0, sizeof b);
    const char *names[10] = {"m", "c", "k", "b0", "b1", "sd", "sv", "sa", "cols", "keep"};
    Py_ssize_t nm = 0;
    PyObject *result = NULL;
    int *part = NULL, *stack = NULL;
    unsigned char *has = NULL;
    for (int i = 0; i < 10; i++) {
        Py_ssize_t count = i < 3 ? n * n : i < 5 ? n * nb : i < 8 ? p * n : n;
        if (i == 8 ? take_indices(args[3 + i], &b[i], nb, "cols", &nm) < 0
                   : take(args[3 + i], &b[i], count, i == 9 ? 'i' : 'd', i == 9, names[i]) < 0)
            goto done;
    }
    const double *m = D(b[0]), *c = D(b[1]), *k = D(b[2]), *b0 = D(b[3]), *b1 = D(b[4]);
    const double *sd = D(b[5]), *sv = D(b[6]), *sa = D(b[7]);
    const int64_t *cols = I64(b[8]);
    int64_t *keep = I64(b[9]);
    part = malloc((size_t)(n ? n : 1) * sizeof(int));
    stack = malloc((size_t)(n ? n : 1) * sizeof(int));
    has = calloc((size_t)(n ? n : 1), 1);
    if (!part || !stack || !has) {
        PyErr_NoMemory();
        goto done;
    }
    for (Py_ssize_t i = 0; i < n; i++)
        part[i] = -1;
    for (Py_ssize_t s = 0; s < n; s++) { /* each part labelled by its least DOF, found depth first */
        if (part[s] >= 0)
            continue;
        Py_ssize_t top = 0;
        stack[top++] = (int)s;
        part[s] = (int)s;
        while (top) {
            Py_ssize_t i = stack[--top];
            for (Py_ssize_t j = 0; j < n; j++) {
                if (part[j] >= 0)
                    continue;
                Py_ssize_t ij = i * n + j, ji = j * n + i;
                if (m[ij] != 0.0 || c[ij] != 0.0 || k[ij] != 0.0 || m[ji] != 0.0 || c[ji] != 0.0 || k[ji] != 0.0) {
                    part[j] = (int)s;
                    stack[top++] = (int)j;
                }
            }
        }
    }
    for (Py_ssize_t i = 0; i < n; i++) { /* bit 1: the inputs load the part; bit 2: an output reads it */
        for (Py_ssize_t jj = 0; jj < nm; jj++) {
            Py_ssize_t at = i * nb + cols[jj];
            if (b0[at] != 0.0 || b1[at] != 0.0) {
                has[part[i]] |= 1;
                break;
            }
        }
        for (Py_ssize_t r = 0; r < p; r++) {
            Py_ssize_t at = r * n + i;
            if (sd[at] != 0.0 || sv[at] != 0.0 || sa[at] != 0.0) {
                has[part[i]] |= 2;
                break;
            }
        }
    }
    Py_ssize_t kept = 0;
    for (Py_ssize_t i = 0; i < n; i++)
        if (has[part[i]] == 3)
            keep[kept++] = i;
    result = PyLong_FromSsize_t(kept);
done:
    free(part);
    free(stack);
    free(has);
    release(b, 10);
    return result;
}

/* lumped(nfull, nb, p, idx, cols, m, c, k, b0, b1, sd, sv, sa, td, tv, a, b, cc, d, e) -> status

   first_order.lumped on the DOFs `idx` and the input columns `cols`: the state matrix `a` (2n x 2n)
   of x = [q, q' - M^-1 B1 w], `b` (2n x nm), `cc` (p x 2n), `d` and `e` (p x nm), before balancing.
   Returns -1 where the part's mass matrix is not diagonal and positive, -2 where `a` is not finite
   (nothing to diagonalise: the caller takes the numpy path, which says why), else whether `e` has a
   non-zero entry. */
static PyObject *lumped(PyObject *Py_UNUSED(self), PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 20) {
        PyErr_SetString(PyExc_TypeError, "lumped: 20 arguments");
        return NULL;
    }
    Py_ssize_t dim[3];
    if (sizes(args, 3, dim) < 0)
        return NULL;
    Py_ssize_t nf = dim[0], nb = dim[1], p = dim[2];
    Buf b[17];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    /* idx and cols first: their lengths give n and nm */
    Py_ssize_t n = 0, nm = 0;
    if (take_indices(args[3], &b[0], nf, "idx", &n) < 0 || take_indices(args[4], &b[1], nb, "cols", &nm) < 0)
        goto done;
    Py_ssize_t n2 = 2 * n;
    {
        const char *names[15] = {"m", "c", "k", "b0", "b1", "sd", "sv", "sa", "td", "tv", "a", "b", "cc", "d", "e"};
        Py_ssize_t count[15] = {nf * nf, nf * nf, nf * nf, nf * nb, nf * nb, p * nf, p * nf, p * nf, p * nb, p * nb,
                                n2 * n2, n2 * nm, p * n2, p * nm, p * nm};
        for (int i = 0; i < 15; i++)
            if (take(args[5 + i], &b[2 + i], count[i], 'd', i >= 10, names[i]) < 0)
                goto done;
    }
    const int64_t *idx = I64(b[0]), *cols = I64(b[1]);
    const double *m = D(b[2]), *c = D(b[3]), *k = D(b[4]), *b0 = D(b[5]), *b1 = D(b[6]);
    const double *sd = D(b[7]), *sv = D(b[8]), *sa = D(b[9]), *td = D(b[10]), *tv = D(b[11]);
    double *a = D(b[12]), *bb = D(b[13]), *cc = D(b[14]), *d = D(b[15]), *e = D(b[16]);
    for (Py_ssize_t i = 0; i < n; i++) /* M diagonal and positive on the part (NaN is neither) */
        for (Py_ssize_t j = 0; j < n; j++) {
            double v = m[idx[i] * nf + idx[j]];
            if (i == j ? !(v > 0.0) : v != 0.0) {
                result = PyLong_FromLong(-1);
                goto done;
            }
        }
    memset(a, 0, (size_t)(n2 * n2) * sizeof(double));
    for (Py_ssize_t i = 0; i < n; i++) {
        Py_ssize_t I = idx[i];
        double ninv = -(1.0 / m[I * nf + I]); /* -M^-1, a row scaling */
        double inv = 1.0 / m[I * nf + I];
        a[i * n2 + n + i] = 1.0;
        double *row = a + (n + i) * n2;
        for (Py_ssize_t j = 0; j < n; j++) {
            row[j] = k[I * nf + idx[j]] * ninv;     /* -M^-1 K */
            row[n + j] = c[I * nf + idx[j]] * ninv; /* -M^-1 C */
        }
        for (Py_ssize_t jj = 0; jj < nm; jj++)
            bb[i * nm + jj] = b1[I * nb + cols[jj]] * inv; /* M^-1 B1 */
    }
    for (Py_ssize_t i = 0; i < n; i++) { /* M^-1 B0 - M^-1 C M^-1 B1 */
        Py_ssize_t I = idx[i];
        double inv = 1.0 / m[I * nf + I];
        const double *row = a + (n + i) * n2 + n;
        for (Py_ssize_t jj = 0; jj < nm; jj++) {
            double s = 0.0;
            for (Py_ssize_t l = 0; l < n; l++)
                s += row[l] * bb[l * nm + jj];
            bb[(n + i) * nm + jj] = s + b0[I * nb + cols[jj]] * inv;
        }
    }
    int has_e = 0;
    for (Py_ssize_t r = 0; r < p; r++) {
        const double *sdr = sd + r * nf, *svr = sv + r * nf, *sar = sa + r * nf;
        for (Py_ssize_t j = 0; j < n2; j++) { /* [Sd, Sv] + Sa [-M^-1 K, -M^-1 C] */
            double s = 0.0;
            for (Py_ssize_t l = 0; l < n; l++)
                s += sar[idx[l]] * a[(n + l) * n2 + j];
            cc[r * n2 + j] = (j < n ? sdr[idx[j]] : svr[idx[j - n]]) + s;
        }
        for (Py_ssize_t jj = 0; jj < nm; jj++) {
            double s = 0.0, t = 0.0; /* [Sv, Sa] b + Td, Sa M^-1 B1 + Tv */
            for (Py_ssize_t l = 0; l < n; l++)
                s += svr[idx[l]] * bb[l * nm + jj];
            for (Py_ssize_t l = 0; l < n; l++)
                s += sar[idx[l]] * bb[(n + l) * nm + jj];
            for (Py_ssize_t l = 0; l < n; l++)
                t += sar[idx[l]] * bb[l * nm + jj];
            d[r * nm + jj] = s + td[r * nb + cols[jj]];
            e[r * nm + jj] = t + tv[r * nb + cols[jj]];
            if (e[r * nm + jj] != 0.0)
                has_e = 1;
        }
    }
    double total = 0.0; /* LAPACK refuses non-finite entries, with a complaint on stderr */
    for (Py_ssize_t i = 0; i < n2 * n2; i++)
        total += a[i];
    result = PyLong_FromLong(isfinite(total) ? has_e : -2);
done:
    release(b, 17);
    return result;
}

/* check_stack(n, nb, p, cols, k, c, m, b0, b1, sd, sv, sa, td, tv, coef)

   modal_check.check_matrices: [K B0 Sd Td; C B1 Sv Tv; M 0 Sa 0] written into the complex `coef`
   (3 x X, X = n n + n nm + p n + p nm) with zero imaginary parts. */
static PyObject *check_stack(PyObject *Py_UNUSED(self), PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 15) {
        PyErr_SetString(PyExc_TypeError, "check_stack: 15 arguments");
        return NULL;
    }
    Py_ssize_t dim[3];
    if (sizes(args, 3, dim) < 0)
        return NULL;
    Py_ssize_t n = dim[0], nb = dim[1], p = dim[2];
    Buf b[12];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    Py_ssize_t nm = 0;
    if (take_indices(args[3], &b[0], nb, "cols", &nm) < 0)
        goto done;
    Py_ssize_t e1 = n * n, e2 = n * (n + nm), e3 = e2 + p * n, x = e3 + p * nm;
    {
        const char *names[11] = {"k", "c", "m", "b0", "b1", "sd", "sv", "sa", "td", "tv", "coef"};
        Py_ssize_t count[11] = {n * n, n * n, n * n, n * nb, n * nb, p * n, p * n, p * n, p * nb, p * nb, 3 * x};
        for (int i = 0; i < 11; i++)
            if (take(args[4 + i], &b[1 + i], count[i], i == 10 ? 'z' : 'd', i == 10, names[i]) < 0)
                goto done;
    }
    const int64_t *cols = I64(b[0]);
    const double *z[3] = {D(b[1]), D(b[2]), D(b[3])}, *bk[2] = {D(b[4]), D(b[5])};
    const double *s[3] = {D(b[6]), D(b[7]), D(b[8])}, *t[2] = {D(b[9]), D(b[10])};
    double *coef = D(b[11]);
    memset(coef, 0, (size_t)(3 * x) * 2 * sizeof(double));
    for (int r = 0; r < 3; r++) {
        double *row = coef + 2 * r * x; /* real parts at even places */
        for (Py_ssize_t i = 0; i < e1; i++)
            row[2 * i] = z[r][i];
        for (Py_ssize_t i = 0; i < n && r < 2; i++)
            for (Py_ssize_t jj = 0; jj < nm; jj++)
                row[2 * (e1 + i * nm + jj)] = bk[r][i * nb + cols[jj]];
        for (Py_ssize_t i = 0; i < p * n; i++)
            row[2 * (e2 + i)] = s[r][i];
        for (Py_ssize_t i = 0; i < p && r < 2; i++)
            for (Py_ssize_t jj = 0; jj < nm; jj++)
                row[2 * (e3 + i * nm + jj)] = t[r][i * nb + cols[jj]];
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release(b, 12);
    return result;
}

/* Stable order of the keys, largest first, NaN last (argsort of their negatives, kind="stable"). */
static void rank_descending(const double *key, int64_t *order, Py_ssize_t count)
{
    for (Py_ssize_t i = 0; i < count; i++) {
        int64_t cur = i;
        double v = key[i];
        Py_ssize_t j = i;
        while (j > 0) {
            double u = key[order[j - 1]];
            int before = isnan(u) ? !isnan(v) : (!isnan(v) && v > u);
            if (!before)
                break;
            order[j] = order[j - 1];
            j--;
        }
        order[j] = cur;
    }
}

/* operands(N, p, nm, K, has_e, zero, wr, wi, vrT, zT, cc, scale, d, e, w, den, limit0, limit_max,
            targets, ranked)

   From dgeev's eigenvalues (wr, wi: N) and real eigenvectors (vrT: VR transposed, N x N), the modal
   inputs z = VR^-1 b (zT: nm x N), the unbalanced output rows cc (p x N) and the balancing scale (N):
   the weights w (p nm x 2K + 1 + has_e) and the denominators' coefficients den (K x 3) of
   modal_sum.weights, and what modal_check.check_scale gives (limit0 and limit_max: p x nm, targets: 2K,
   ranked: K), over the K poles with Im >= 0 (a pair's upper pole comes first, its conjugate next). */
static PyObject *operands(PyObject *Py_UNUSED(self), PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 20) {
        PyErr_SetString(PyExc_TypeError, "operands: 20 arguments");
        return NULL;
    }
    Py_ssize_t dim[5];
    if (sizes(args, 5, dim) < 0)
        return NULL;
    Py_ssize_t N = dim[0], p = dim[1], nm = dim[2], K = dim[3], has_e = dim[4] != 0;
    double zero = PyFloat_AsDouble(args[5]);
    if (zero == -1.0 && PyErr_Occurred())
        return NULL;
    Py_ssize_t kk = 2 * K + 1 + has_e;
    Buf b[14];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    double *lx = NULL;
    const char *names[14] = {"wr", "wi", "vrT", "zT", "cc", "scale", "d", "e", "w", "den", "limit0", "limit_max",
                             "targets", "ranked"};
    Py_ssize_t count[14] = {N, N, N * N, nm * N, p * N, N, p * nm, p * nm, p * nm * kk, 3 * K, p * nm, p * nm, 2 * K, K};
    for (int i = 0; i < 14; i++)
        if (take(args[6 + i], &b[i], count[i], i == 13 ? 'i' : 'd', i >= 8, names[i]) < 0)
            goto done;
    const double *wr = D(b[0]), *wi = D(b[1]), *vrT = D(b[2]), *zT = D(b[3]), *cc = D(b[4]), *scale = D(b[5]);
    const double *d = D(b[6]), *e = D(b[7]);
    double *w = D(b[8]), *den = D(b[9]), *limit0 = D(b[10]), *limit_max = D(b[11]), *targets = D(b[12]);
    int64_t *ranked = I64(b[13]);
    if (K < 1) {
        PyErr_SetString(PyExc_ValueError, "operands: no pole with Im >= 0");
        goto done;
    }
    /* per kept pole: L = lx + i ly (p), zc = zx + i zy (nm), |L|, |R|, λ, decay, |λ|; and the scaled rows */
    size_t per = (size_t)(2 * p + 2 * nm + p + nm + 5);
    lx = malloc(((size_t)K * per + (size_t)(p * N)) * sizeof(double));
    if (!lx) {
        PyErr_NoMemory();
        goto done;
    }
    double *ly = lx + K * p, *zx = ly + K * p, *zy = zx + K * nm, *lmag = zy + K * nm, *rmag = lmag + K * p;
    double *lre = rmag + K * nm, *lim = lre + K, *mag = lim + K, *decay = mag + K, *sens = decay + K;
    double *ccs = sens + K;
    for (Py_ssize_t i = 0; i < p; i++) /* cc *= scale */
        for (Py_ssize_t l = 0; l < N; l++)
            ccs[i * N + l] = cc[i * N + l] * scale[l];
    Py_ssize_t q = 0;
    for (Py_ssize_t j = 0; j < N; j++) {
        if (wi[j] < 0.0)
            continue;
        int pair = wi[j] > 0.0;
        if (q == K || (pair && j + 1 >= N)) {
            PyErr_SetString(PyExc_ValueError, "operands: K does not match the poles with Im >= 0");
            goto done;
        }
        const double *vx = vrT + j * N, *vy = vrT + (j + pair) * N;
        for (Py_ssize_t i = 0; i < p; i++) { /* L = c x + i c y */
            double sx = 0.0, sy = 0.0;
            for (Py_ssize_t l = 0; l < N; l++) {
                sx += ccs[i * N + l] * vx[l];
                sy += ccs[i * N + l] * vy[l];
            }
            lx[q * p + i] = sx;
            ly[q * p + i] = pair ? sy : sy * 0.0;
            lmag[q * p + i] = hypot(lx[q * p + i], ly[q * p + i]);
        }
        for (Py_ssize_t jj = 0; jj < nm; jj++) { /* zc = z_x + i z_y */
            double x = zT[jj * N + j], y = zT[jj * N + j + pair];
            zx[q * nm + jj] = x;
            zy[q * nm + jj] = pair ? y : y * 0.0;
            rmag[q * nm + jj] = hypot(x, zy[q * nm + jj]) * (pair ? 0.5 : 1.0);
        }
        lre[q] = wr[j];
        lim[q] = wi[j];
        q++;
    }
    if (q != K) {
        PyErr_SetString(PyExc_ValueError, "operands: K does not match the poles with Im >= 0");
        goto done;
    }
    /* check_scale */
    double reach = 0.0;
    int undamped = 0;
    for (Py_ssize_t j = 0; j < N; j++) {
        double dj = fabs(wr[j]);
        if (dj == 0.0)
            undamped = 1;
        reach += 1.0 / dj;
    }
    if (undamped)
        reach = INFINITY;
    for (Py_ssize_t i = 0; i < p; i++) {
        double lm = lmag[i];
        for (Py_ssize_t t = 1; t < K; t++)
            lm = nanmax(lm, lmag[t * p + i]);
        lm *= zero;
        for (Py_ssize_t jj = 0; jj < nm; jj++) {
            double rm = rmag[jj];
            for (Py_ssize_t t = 1; t < K; t++)
                rm = nanmax(rm, rmag[t * nm + jj]);
            limit0[i * nm + jj] = lm * rm;
            limit_max[i * nm + jj] = reach * (lm * rm);
        }
    }
    for (Py_ssize_t t = 0; t < K; t++) {
        mag[t] = hypot(lre[t], lim[t]);
        decay[t] = nanmax(fabs(lre[t]), 1e-12 * mag[t] + DBL_MIN);
        sens[t] = 0.0;
        targets[t] = lim[t];
        targets[K + t] = mag[t];
    }
    int first = 1;
    for (Py_ssize_t i = 0; i < p; i++)
        for (Py_ssize_t jj = 0; jj < nm; jj++) {
            double top = 0.0; /* the pair's largest resonance |L||R| / decay */
            for (Py_ssize_t t = 0; t < K; t++) {
                double r = lmag[t * p + i] * (rmag[t * nm + jj] / decay[t]);
                top = t ? nanmax(top, r) : r;
            }
            top = nanmax(top, DBL_MIN);
            for (Py_ssize_t t = 0; t < K; t++) {
                double share = lmag[t * p + i] * (rmag[t * nm + jj] / decay[t]) / top;
                sens[t] = first ? share : nanmax(sens[t], share);
            }
            first = 0;
        }
    for (Py_ssize_t t = 0; t < K; t++)
        sens[t] *= mag[t] / decay[t];
    rank_descending(sens, ranked, K);
    /* weights: α = Re(L conj(zc)), β = −Re(L conj(zc) conj(λ)), then D and E */
    for (Py_ssize_t i = 0; i < p; i++)
        for (Py_ssize_t jj = 0; jj < nm; jj++) {
            double *row = w + (i * nm + jj) * kk;
            for (Py_ssize_t t = 0; t < K; t++) {
                double ax = lx[t * p + i], ay = ly[t * p + i], bx = zx[t * nm + jj], by = -zy[t * nm + jj];
                double rr = ax * bx - ay * by, ri = ax * by + ay * bx;
                row[K + t] = rr;
                row[t] = -(rr * lre[t] - ri * (-lim[t]));
            }
            row[2 * K] = d[i * nm + jj];
            if (has_e)
                row[2 * K + 1] = e[i * nm + jj];
        }
    for (Py_ssize_t t = 0; t < K; t++) {
        den[3 * t] = lre[t] * lre[t] + lim[t] * lim[t];
        den[3 * t + 1] = lre[t] * -2.0;
        den[3 * t + 2] = 1.0;
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    free(lx);
    release(b, 14);
    return result;
}

static PyMethodDef methods[] = {
    {"observed", (PyCFunction)(void (*)(void))observed, METH_FASTCALL, "The DOFs of the parts the inputs reach and the outputs read."},
    {"lumped", (PyCFunction)(void (*)(void))lumped, METH_FASTCALL, "The first-order form of a diagonal-mass part, before balancing."},
    {"check_stack", (PyCFunction)(void (*)(void))check_stack, METH_FASTCALL, "The modal check's matrices by power of i omega."},
    {"operands", (PyCFunction)(void (*)(void))operands, METH_FASTCALL, "The modal sum's weights and the check's scale."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_operand_kernel",
                                    "The small-matrix stage of the modal frequency response, compiled.", -1, methods,
                                    NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__operand_kernel(void) { return PyModule_Create(&module); }
