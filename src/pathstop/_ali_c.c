/*
 * pathstop._ali_c: the robust arc-length interpolation "ali" of pathstop.methods.ali, compiled.
 *
 * This is a port of src/pathstop/methods/ali/method.py (class Ali) and final_approach.py,
 * src/pathstop/curve.py (quintic segments, SegmentCache), the reduced acceleration limit of
 * src/pathstop/final_stop.py and the per-axis stop of src/pathstop/methods/axis_stop.py, made to
 * give the SAME BITS as the Python reference: every command q, every s and every StepOutcome
 * field, every step. The two diagnostics the stopper computes every cycle, desired_ratio and
 * path_distance of src/pathstop/stopper.py, are here too, with the same bits, and the reading
 * of a plain float64 sample (plain_sample). method.py is the
 * readable reference and documents the method (the stages named below are those of
 * its module docstring, the equation numbers those of the paper); this file follows it function
 * by function, in the same floating-point operation order:
 *
 * - Python evaluates left to right: ``a + b + c`` is ``(a + b) + c`` and ``t * 5.0 * f`` is
 *   ``(t * 5.0) * f``; every expression here is parenthesised the way Python groups it.
 * - ``max(a, b)`` returns ``b`` only if ``b > a`` (the first argument on ties, and NaN-safe in
 *   the same way); ``min(a, b)`` returns ``b`` only if ``b < a``: py_max2/py_min2/py_max3.
 * - ``int * float`` converts the int to a double first, ``(kappa + 1) * kappa / 2.0``
 *   multiplies the ints first; math.floor/ceil/int() give ints (kept as 64-bit integers, with
 *   the Python functions called for values too large for that, so that nothing is rounded
 *   differently).
 * - float division by zero, math.sqrt of a negative number, ``x ** y`` overflowing and
 *   floor/ceil/int of NaN or infinity raise the exceptions Python raises.
 * - the extension must be compiled without contraction of a * b + c into fused multiply-adds
 *   (-ffp-contract=off, see setup.py), or the bits differ.
 *
 * Segment coefficients are cached as SegmentCache caches them: by segment index, cleared when
 * path.revision changes, 32 oldest indices dropped when more than 64 are kept. A segment depends
 * only on received samples, so whether it comes from the cache never changes a result. The
 * segment bounds of stage 3b (recoverable.py) are cached as SegmentBounds caches them: by
 * segment index, cleared when path.revision changes and at reset.
 *
 * The Python class pathstop.methods.ali.compiled.AliCompiled derives from AliCore and
 * BrakingMethod; it passes the fields of AliOptions and Tuning (pathstop.methods.ali.options and
 * .tuning) to AliCore.__init__.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------------
 * objects taken from the Python package at import */

static PyObject *StepOutcome_type;       /* pathstop.methods.base.StepOutcome */
static PyObject *ActiveConstraint_type;  /* pathstop.status.ActiveConstraint */
static PyObject *kind_acc;               /* ConstraintKind.ACCELERATION */
static PyObject *kind_jerk;              /* ConstraintKind.JERK */
static PyObject *py_steps_for_ratio;     /* pathstop.final_stop._steps_for_ratio */
static PyObject *py_reduced_limit;       /* pathstop.final_stop.reduced_acceleration_limit */
static PyObject *py_reduced_limits;      /* pathstop.final_stop.reduced_acceleration_limits */
static PyObject *py_ramp_down_loss;      /* pathstop.methods.axis_stop._ramp_down_loss */
static int outcome_fast_alloc;           /* StepOutcome can be allocated like a tuple */

static PyObject *str_samples, *str_offset, *str_revision, *str_n_axes, *str_share;
static PyObject *str_jerk_share;
static PyObject *str_acc_target, *str_jerk_target, *str_acc_check, *str_jerk_check;
static PyObject *str_final_stop;

/* ---------------------------------------------------------------------------------------------
 * Python float semantics
 *
 * Arithmetic errors set a Python exception (the first one only) and return a harmless value; a
 * step checks PyErr_Occurred() before it returns a result, and the loops below all end. */

static void
set_error(PyObject *type, const char *message)
{
    if (!PyErr_Occurred()) {
        PyErr_SetString(type, message);
    }
}

static inline double
py_max2(double a, double b)
{
    return (b > a) ? b : a;
}

static inline double
py_min2(double a, double b)
{
    return (b < a) ? b : a;
}

static inline double
py_max3(double a, double b, double c)
{
    double r = a;
    if (b > r) {
        r = b;
    }
    if (c > r) {
        r = c;
    }
    return r;
}

/* a / b for floats: ZeroDivisionError for b == 0 */
static inline double
py_div(double a, double b)
{
    if (b == 0.0) {
        set_error(PyExc_ZeroDivisionError, "float division by zero");
        return NAN;
    }
    return a / b;
}

/* math.sqrt: ValueError for a negative argument */
static inline double
py_sqrt(double x)
{
    double r = sqrt(x);
    if (isnan(r) && !isnan(x)) {
        set_error(PyExc_ValueError, "math domain error");
    }
    return r;
}

/* x ** y for floats, following CPython's float_pow (special cases, then the platform pow) */
static double
py_pow(double iv, double iw)
{
    if (iw == 0.0) {
        return 1.0;
    }
    if (isnan(iv)) {
        return iv;
    }
    if (isnan(iw)) {
        return iv == 1.0 ? 1.0 : iw;
    }
    if (isinf(iw) || isinf(iv) || iv <= 0.0) {
        /* not reached by ali's arguments (a square and a cube root of non-negative numbers);
           defer to Python for the exact special cases and errors */
        PyObject *a, *b, *r;
        double out;
        if (PyErr_Occurred()) {
            return NAN;
        }
        a = PyFloat_FromDouble(iv);
        b = PyFloat_FromDouble(iw);
        r = (a && b) ? PyNumber_Power(a, b, Py_None) : NULL;
        Py_XDECREF(a);
        Py_XDECREF(b);
        if (r == NULL) {
            return NAN;
        }
        if (!PyFloat_Check(r)) {
            /* a complex result: the next comparison in Python raises TypeError */
            Py_DECREF(r);
            set_error(PyExc_TypeError, "a negative number raised to a fractional power");
            return NAN;
        }
        out = PyFloat_AS_DOUBLE(r);
        Py_DECREF(r);
        return out;
    }
    if (iv == 1.0) {
        return 1.0;
    }
    {
        double ix = pow(iv, iw);
        if (isinf(ix)) {
            set_error(PyExc_OverflowError, "(34, 'Numerical result out of range')");
        }
        return ix;
    }
}

#define BIG_INT 4611686018427387904.0 /* 2**62: integers below it are exact in 64 bits */

/* x rounded to the integral value r (floor or ceil of x) as an integer, with Python's errors
   for NaN and infinity; values beyond +-2**62 are clamped (they index nothing) */
static int
py_integral(double x, double r, long long *out)
{
    if (isnan(x)) {
        set_error(PyExc_ValueError, "cannot convert float NaN to integer");
        return -1;
    }
    if (isinf(x)) {
        set_error(PyExc_OverflowError, "cannot convert float infinity to integer");
        return -1;
    }
    if (r >= BIG_INT) {
        *out = (long long)BIG_INT;
    }
    else if (r <= -BIG_INT) {
        *out = -(long long)BIG_INT;
    }
    else {
        *out = (long long)r;
    }
    return 0;
}

/* math.floor(x) as an integer */
static int
py_floor(double x, long long *out)
{
    return py_integral(x, floor(x), out);
}

/* ---------------------------------------------------------------------------------------------
 * the desired path as the step reads it */

typedef struct {
    PyObject *samples; /* list of lists of floats (borrowed for the step) */
    Py_ssize_t len;
    long long offset;
    long long newest; /* path.newest = offset + len(samples) - 1 */
    long long revision;
    Py_ssize_t n; /* path.n_axes */
    const double *predicted; /* not NULL: the last n_predicted of the len samples, row by row,
                                not in the list */
    Py_ssize_t n_predicted;
    double share; /* path.share: the largest share of a limit a received sample used */
    double jerk_share; /* path.jerk_share: the same of a jerk limit */
} PathView;

/* values of a sequence of n numbers into out */
static int
read_vector(PyObject *seq, Py_ssize_t n, double *out, const char *what)
{
    Py_ssize_t i, size;
    PyObject **items;
    PyObject *fast;
    if (PyList_CheckExact(seq) || PyTuple_CheckExact(seq)) {
        fast = seq;
        Py_INCREF(fast);
    }
    else {
        fast = PySequence_Fast(seq, what);
        if (fast == NULL) {
            return -1;
        }
    }
    size = PySequence_Fast_GET_SIZE(fast);
    if (size != n) {
        Py_DECREF(fast);
        PyErr_Format(PyExc_ValueError, "%s has %zd values, expected n_axes = %zd", what, size,
                     n);
        return -1;
    }
    items = PySequence_Fast_ITEMS(fast);
    for (i = 0; i < n; i++) {
        PyObject *x = items[i];
        if (PyFloat_CheckExact(x)) {
            out[i] = PyFloat_AS_DOUBLE(x);
        }
        else {
            out[i] = PyFloat_AsDouble(x);
            if (out[i] == -1.0 && PyErr_Occurred()) {
                Py_DECREF(fast);
                return -1;
            }
        }
    }
    Py_DECREF(fast);
    return 0;
}

/* sample m (an absolute index): ``path.samples[m - path.offset]``, with Python's indexing
   (a negative position counts from the end) */
static int
read_sample(const PathView *p, long long m, double *out)
{
    long long i = m - p->offset;
    if (i < 0) {
        i += p->len;
    }
    if (i < 0 || i >= p->len) {
        set_error(PyExc_IndexError, "list index out of range");
        return -1;
    }
    if (p->predicted != NULL && i >= p->len - p->n_predicted) {
        memcpy(out, p->predicted + (i - (p->len - p->n_predicted)) * p->n,
               sizeof(double) * (size_t)p->n);
        return 0;
    }
    return read_vector(PyList_GET_ITEM(p->samples, (Py_ssize_t)i), p->n, out, "a sample");
}

/* an argument as an integer or a float, with Python's error where it is not one */
static int
arg_long(PyObject *x, long long *out)
{
    *out = PyLong_AsLongLong(x);
    return (*out == -1 && PyErr_Occurred()) ? -1 : 0;
}

static int
arg_double(PyObject *x, double *out)
{
    *out = PyFloat_AsDouble(x);
    return (*out == -1.0 && PyErr_Occurred()) ? -1 : 0;
}

static long long
get_int_attr(PyObject *obj, PyObject *name, int *error)
{
    long long value;
    PyObject *x = PyObject_GetAttr(obj, name);
    if (x == NULL) {
        *error = 1;
        return 0;
    }
    value = PyLong_AsLongLong(x);
    Py_DECREF(x);
    if (value == -1 && PyErr_Occurred()) {
        *error = 1;
    }
    return value;
}

/* fills p; p->samples is a new reference on success */
static int
read_path(PyObject *path, PathView *p)
{
    int error = 0;
    p->samples = PyObject_GetAttr(path, str_samples);
    if (p->samples == NULL) {
        return -1;
    }
    if (!PyList_Check(p->samples)) {
        PyErr_SetString(PyExc_TypeError, "path.samples must be a list");
        Py_CLEAR(p->samples);
        return -1;
    }
    p->len = PyList_GET_SIZE(p->samples);
    p->offset = get_int_attr(path, str_offset, &error);
    if (!error) {
        p->revision = get_int_attr(path, str_revision, &error);
    }
    if (!error) {
        p->n = (Py_ssize_t)get_int_attr(path, str_n_axes, &error);
    }
    if (!error && p->n < 1) {
        PyErr_SetString(PyExc_ValueError, "path.n_axes must be at least 1");
        error = 1;
    }
    if (!error) {
        PyObject *x = PyObject_GetAttr(path, str_share);
        error = x == NULL || arg_double(x, &p->share) < 0;
        Py_XDECREF(x);
    }
    if (!error) {
        PyObject *x = PyObject_GetAttr(path, str_jerk_share);
        error = x == NULL || arg_double(x, &p->jerk_share) < 0;
        Py_XDECREF(x);
    }
    if (error) {
        Py_CLEAR(p->samples);
        return -1;
    }
    p->newest = p->offset + (long long)p->len - 1;
    p->predicted = NULL;
    p->n_predicted = 0;
    return 0;
}

/* ---------------------------------------------------------------------------------------------
 * segment coefficients (pathstop.curve) and their cache (SegmentCache)
 *
 * A segment is 6 vectors of n doubles, c0..c5: q(m + t) = c0 + c1 t + ... + c5 t^5. */

#define CACHE_KEEP 64  /* more than this many segments: drop the 32 smallest indices */
#define CACHE_DROP 32
#define CACHE_SLOTS (CACHE_KEEP + 1)
#define CACHE_TABLE 256 /* open addressing, a power of two well above CACHE_SLOTS */

typedef struct {
    long long revision;           /* SegmentCache._revision */
    Py_ssize_t n;                 /* axes the storage is sized for (0: none yet) */
    int count;
    long long keys[CACHE_SLOTS];  /* segment index per slot */
    unsigned char used[CACHE_SLOTS];
    short table[CACHE_TABLE];     /* slot + 1 per hash position, 0 for empty */
    double *coef;                 /* CACHE_SLOTS * 6 * n */
} SegCache;

static void
cache_init(SegCache *c)
{
    memset(c, 0, sizeof(*c));
    c->revision = -1;
}

static void
cache_clear(SegCache *c)
{
    c->count = 0;
    memset(c->used, 0, sizeof(c->used));
    memset(c->table, 0, sizeof(c->table));
}

static void
cache_free(SegCache *c)
{
    PyMem_Free(c->coef);
    c->coef = NULL;
    c->n = 0;
    cache_clear(c);
}

static int
cache_ensure(SegCache *c, Py_ssize_t n)
{
    if (c->n == n) {
        return 0;
    }
    PyMem_Free(c->coef);
    c->coef = PyMem_Malloc(sizeof(double) * CACHE_SLOTS * 6 * (size_t)n);
    if (c->coef == NULL) {
        c->n = 0;
        PyErr_NoMemory();
        return -1;
    }
    c->n = n;
    cache_clear(c);
    return 0;
}

static inline unsigned
cache_hash(long long m)
{
    return (unsigned)((unsigned long long)m & (CACHE_TABLE - 1));
}

static int
cache_find(const SegCache *c, long long m)
{
    unsigned h = cache_hash(m);
    for (;;) {
        int slot = c->table[h];
        if (slot == 0) {
            return -1;
        }
        if (c->keys[slot - 1] == m) {
            return slot - 1;
        }
        h = (h + 1) & (CACHE_TABLE - 1);
    }
}

static void
cache_insert_key(SegCache *c, int slot)
{
    unsigned h = cache_hash(c->keys[slot]);
    while (c->table[h] != 0) {
        h = (h + 1) & (CACHE_TABLE - 1);
    }
    c->table[h] = (short)(slot + 1);
}

static int
compare_keys(const void *a, const void *b)
{
    long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

/* the hash table and count anew from the used slots (after slots were dropped) */
static void
cache_rebuild(SegCache *c)
{
    int i;
    memset(c->table, 0, sizeof(c->table));
    c->count = 0;
    for (i = 0; i < CACHE_SLOTS; i++) {
        if (c->used[i]) {
            cache_insert_key(c, i);
            c->count++;
        }
    }
}

/* ``for old in sorted(segments)[:32]: del segments[old]`` */
static void
cache_evict(SegCache *c)
{
    long long sorted[CACHE_SLOTS];
    long long cut;
    int i, count = 0;
    for (i = 0; i < CACHE_SLOTS; i++) {
        if (c->used[i]) {
            sorted[count++] = c->keys[i];
        }
    }
    qsort(sorted, (size_t)count, sizeof(long long), compare_keys);
    cut = sorted[CACHE_DROP - 1]; /* keys are distinct: drop every key <= the 32nd smallest */
    for (i = 0; i < CACHE_SLOTS; i++) {
        if (c->used[i] && c->keys[i] <= cut) {
            c->used[i] = 0;
        }
    }
    cache_rebuild(c);
}

/* SegmentCache.forget(m): drop segment m if cached (and re-place the keys after it in its
   run of the table, which a lookup must still reach) */
static void
cache_forget(SegCache *c, long long m)
{
    unsigned h = cache_hash(m);
    int slot;
    for (;;) {
        slot = c->table[h];
        if (slot == 0) {
            return;
        }
        if (c->keys[slot - 1] == m) {
            break;
        }
        h = (h + 1) & (CACHE_TABLE - 1);
    }
    c->used[slot - 1] = 0;
    c->table[h] = 0;
    c->count--;
    for (h = (h + 1) & (CACHE_TABLE - 1); c->table[h] != 0; h = (h + 1) & (CACHE_TABLE - 1)) {
        slot = c->table[h];
        c->table[h] = 0;
        cache_insert_key(c, slot - 1);
    }
}

/* curve.segment(path, m) into out (6 n doubles): the quintic Hermite segment from m to m + 1
   with the backward tangents T and curvatures C of curve.tangent and curve.curvature */
static int
compute_segment(const PathView *p, long long m, double *out)
{
    Py_ssize_t i, n = p->n;
    double p0[n], p1[n], b1[n], b2[n], b3[n];
    double *c0 = out, *c1 = out + n, *c2 = out + 2 * n, *c3 = out + 3 * n, *c4 = out + 4 * n,
           *c5 = out + 5 * n;
    double v1[n], a0[n], a1[n];
    long long mm1 = m - 1 > 0 ? m - 1 : 0, mm2 = m - 2 > 0 ? m - 2 : 0;
    long long mm3 = m - 3 > 0 ? m - 3 : 0, m0 = m > 0 ? m : 0;
    /* p0 = samples[m], p1 = samples[m + 1] */
    if (read_sample(p, m, p0) < 0 || read_sample(p, m + 1, p1) < 0) {
        return -1;
    }
    /* v0 = tangent(m), a0 = curvature(m): samples m, max(m-1, 0), max(m-2, 0), max(m-3, 0) */
    if (read_sample(p, mm1, b1) < 0 || read_sample(p, mm2, b2) < 0 ||
        read_sample(p, mm3, b3) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        c1[i] = ((((11.0 * p0[i]) - (18.0 * b1[i])) + (9.0 * b2[i])) - (2.0 * b3[i])) / 6.0;
        a0[i] = (((2.0 * p0[i]) - (5.0 * b1[i])) + (4.0 * b2[i])) - b3[i];
    }
    /* v1 = tangent(m + 1), a1 = curvature(m + 1): samples m+1, max(m, 0), max(m-1, 0),
       max(m-2, 0) */
    if (read_sample(p, m0, b3) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        v1[i] = ((((11.0 * p1[i]) - (18.0 * b3[i])) + (9.0 * b1[i])) - (2.0 * b2[i])) / 6.0;
        a1[i] = (((2.0 * p1[i]) - (5.0 * b3[i])) + (4.0 * b1[i])) - b2[i];
    }
    for (i = 0; i < n; i++) {
        double d = p1[i] - p0[i];
        double v0 = c1[i];
        c0[i] = p0[i];
        c3[i] = ((((10.0 * d) - (6.0 * v0)) - (4.0 * v1[i])) - (1.5 * a0[i])) + (0.5 * a1[i]);
        c4[i] = ((((-15.0 * d) + (8.0 * v0)) + (7.0 * v1[i])) + (1.5 * a0[i])) - a1[i];
        c5[i] = ((((6.0 * d) - (3.0 * v0)) - (3.0 * v1[i])) - (0.5 * a0[i])) + (0.5 * a1[i]);
        c2[i] = 0.5 * a0[i];
    }
    return 0;
}

/* SegmentCache.get(path, m): coefficients of segment m, valid until the next get */
static const double *
cache_get(SegCache *c, const PathView *p, long long m)
{
    int slot;
    double *coef;
    if (cache_ensure(c, p->n) < 0) {
        return NULL;
    }
    if (p->revision != c->revision) {
        cache_clear(c);
        c->revision = p->revision;
    }
    slot = cache_find(c, m);
    if (slot >= 0) {
        return c->coef + (size_t)slot * 6 * (size_t)c->n;
    }
    for (slot = 0; slot < CACHE_SLOTS; slot++) {
        if (!c->used[slot]) {
            break;
        }
    }
    coef = c->coef + (size_t)slot * 6 * (size_t)c->n;
    if (compute_segment(p, m, coef) < 0) {
        return NULL;
    }
    c->keys[slot] = m;
    c->used[slot] = 1;
    cache_insert_key(c, slot);
    c->count++;
    if (c->count > CACHE_KEEP) {
        cache_evict(c); /* the slot's values stay in place until the next get */
    }
    return coef;
}

/* ---------------------------------------------------------------------------------------------
 * segment bounds (stage 3b, recoverable.py SegmentBounds)
 *
 * Row m is, per derivative c', c'' of segment m, the least and the greatest of its Bernstein
 * coefficients, and the third difference of the samples at m as both bounds of c''': lo1,
 * hi1, lo2, hi2, lo3, hi3, 6 n doubles. Kept in a window of
 * consecutive indices from base, cleared when path.revision changes (and at reset) as
 * SegmentBounds keeps them; a row depends only on received samples, so whether it was cached
 * never changes a result. The window starts anew at the lowest row asked for when it must move
 * or grow (rows behind s are not asked for again). */

typedef struct {
    long long revision; /* SegmentBounds._revision */
    Py_ssize_t n;       /* axes the rows are sized for (0: none yet) */
    long long base;     /* segment index of row 0 */
    Py_ssize_t cap;     /* rows in the window */
    double *rows;       /* cap * 6 n */
    unsigned char *valid;
} BoundsCache;

static void
bounds_init(BoundsCache *c)
{
    memset(c, 0, sizeof(*c));
    c->revision = -1;
}

static void
bounds_clear(BoundsCache *c)
{
    if (c->valid != NULL) {
        memset(c->valid, 0, (size_t)c->cap);
    }
}

static void
bounds_free(BoundsCache *c)
{
    PyMem_Free(c->rows);
    PyMem_Free(c->valid);
    c->rows = NULL;
    c->valid = NULL;
    c->cap = 0;
    c->n = 0;
}

/* min(values) and max(values) as Python takes them: the first of equal ones */
static double
seq_min(const double *x, int count)
{
    int k;
    double m = x[0];
    for (k = 1; k < count; k++) {
        if (x[k] < m) {
            m = x[k];
        }
    }
    return m;
}

static double
seq_max(const double *x, int count)
{
    int k;
    double m = x[0];
    for (k = 1; k < count; k++) {
        if (x[k] > m) {
            m = x[k];
        }
    }
    return m;
}

/* _segment_bounds(cache.get(path, m), the third difference at m) into out (6 n doubles) */
static int
compute_bounds(SegCache *cache, const PathView *p, long long m, double *out)
{
    Py_ssize_t i, n = p->n;
    const double *coef;
    double x0[n], x1[n], x2[n], x3[n];
    if (read_sample(p, m - 2, x0) < 0 || read_sample(p, m - 1, x1) < 0 ||
        read_sample(p, m, x2) < 0 || read_sample(p, m + 1, x3) < 0) {
        return -1;
    }
    coef = cache_get(cache, p, m);
    if (coef == NULL) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        double a1 = coef[n + i], a2 = coef[2 * n + i], a3 = coef[3 * n + i];
        double a4 = coef[4 * n + i], a5 = coef[5 * n + i];
        double first[5], second[4];
        double third = ((x3[i] - (3.0 * x2[i])) + (3.0 * x1[i])) - x0[i];
        /* c'(t) = a1 + 2 a2 t + 3 a3 t^2 + 4 a4 t^3 + 5 a5 t^4, degree 4 */
        first[0] = a1;
        first[1] = a1 + (0.5 * a2);
        first[2] = (a1 + a2) + (0.5 * a3);
        first[3] = ((a1 + (1.5 * a2)) + (1.5 * a3)) + a4;
        first[4] = (((a1 + (2.0 * a2)) + (3.0 * a3)) + (4.0 * a4)) + (5.0 * a5);
        /* c''(t) = 2 a2 + 6 a3 t + 12 a4 t^2 + 20 a5 t^3, degree 3 */
        second[0] = 2.0 * a2;
        second[1] = (2.0 * a2) + (2.0 * a3);
        second[2] = ((2.0 * a2) + (4.0 * a3)) + (4.0 * a4);
        second[3] = (((2.0 * a2) + (6.0 * a3)) + (12.0 * a4)) + (20.0 * a5);
        out[i] = seq_min(first, 5);
        out[n + i] = seq_max(first, 5);
        out[2 * n + i] = seq_min(second, 4);
        out[3 * n + i] = seq_max(second, 4);
        out[4 * n + i] = third;
        out[5 * n + i] = third;
    }
    return 0;
}

/* the rows lo <= m < hi (SegmentBounds.at of each, in order), read by bounds_row until the
   next bounds_fill */
static int
bounds_fill(BoundsCache *c, SegCache *cache, const PathView *p, long long lo, long long hi)
{
    long long m;
    Py_ssize_t width = 6 * p->n;
    if (hi <= lo) {
        return 0;
    }
    if (p->revision != c->revision) {
        bounds_clear(c);
        c->revision = p->revision;
    }
    if (c->n != p->n) {
        bounds_free(c);
        c->n = p->n;
    }
    if (c->cap == 0 || lo < c->base || hi > c->base + (long long)c->cap) {
        /* a new window from lo, with the rows already made that fall in it */
        Py_ssize_t cap = (Py_ssize_t)(hi - lo) * 2 + 64;
        double *rows = PyMem_Malloc(sizeof(double) * (size_t)cap * (size_t)width);
        unsigned char *valid = PyMem_Calloc((size_t)cap, 1);
        if (rows == NULL || valid == NULL) {
            PyMem_Free(rows);
            PyMem_Free(valid);
            PyErr_NoMemory();
            return -1;
        }
        for (m = lo; m < lo + (long long)cap; m++) {
            long long old = m - c->base;
            if (c->cap > 0 && old >= 0 && old < (long long)c->cap && c->valid[old]) {
                memcpy(rows + (m - lo) * width, c->rows + old * width,
                       sizeof(double) * (size_t)width);
                valid[m - lo] = 1;
            }
        }
        PyMem_Free(c->rows);
        PyMem_Free(c->valid);
        c->rows = rows;
        c->valid = valid;
        c->cap = cap;
        c->base = lo;
    }
    for (m = lo; m < hi; m++) {
        if (!c->valid[m - c->base]) {
            if (compute_bounds(cache, p, m, c->rows + (m - c->base) * width) < 0) {
                return -1;
            }
            c->valid[m - c->base] = 1;
        }
    }
    return 0;
}

static inline const double *
bounds_row(const BoundsCache *c, long long m)
{
    return c->rows + (size_t)(m - c->base) * 6 * (size_t)c->n;
}

/* ---------------------------------------------------------------------------------------------
 * the method's state */

typedef struct {
    PyObject_HEAD
    /* tunables: the fields of AliOptions and Tuning */
    double final_share;
    int capacity_window;
    int newton_steps;
    int search_points;
    double *plan_jerk_factors;
    int n_factors;
    int plan_factors_skipped; /* factors not tried while a checked plan exists */
    int plan_max_steps;
    long long replan_every;
    double reach_margin;
    double *fractions; /* geometry_fractions */
    int n_fractions;
    double join_share;
    double reach_floor;
    double arrival_credit;
    double straight_reach_floor;
    double straight_arrival_credit;
    double beyond_reserve;
    int rescue_points;
    int rescue_halvings; /* then shares 2^-j of the interval, j up to this */
    int viable_depth;    /* steps checked after the chosen one */
    int wide_search;     /* settle searches all of [s1, newest] if the plan's sides fail */
    int viable_cubic_depth; /* steps viable() also checks on the cubic extrapolation */
    double viable_margin; /* share of each limit kept free in those steps */
    double straight_tolerance;
    int joint_newton_steps;
    double rest_margin;
    double line_share;
    int line_newton_steps;
    double line_alignment;
    int line_samples_after; /* received samples on the line after the one the stop ends before */
    int line_stop_at_rest;  /* the line stop also where the desired comes to rest */
    double rest_line_share; /* line_share of that line stop */
    double joint_final_share; /* final_share of the joint-space ramp of straight paths */
    double joint_straight_share; /* ... until it meets a bend, where the desired keeps moving */
    double rest_stop_share;   /* the joint-space ramp where the desired comes to rest: its share */
    int rest_stop_recheck;    /* ... also from a later step on */
    int rest_newton_steps;    /* joint_newton_steps where the desired comes to rest */
    int rest_onset_ramp;      /* ... the joint-space ramp while each axis' own braking builds */
    int joint_range_newton_steps; /* the range linearised again where the joint ramp put s */
    int has_program_share; /* AliOptions.program_share is not None */
    double program_share;  /* ... the share of each limit the desired may use, at least */
    int recoverable;       /* stage 3b runs */
    /* state (the attributes of Ali) */
    SegCache cache;
    BoundsCache bounds; /* Ali._bounds */
    int has_hist; /* _s_hist is not None */
    double s_hist[3];
    double *capacities; /* the last capacity_window upward capacities, oldest first */
    int n_capacities;
    double *plan; /* _plan: plan[plan_start:plan_len]; None when empty */
    Py_ssize_t plan_start, plan_len;
    double *plan_new; /* scratch for _braking_plan */
    Py_ssize_t plan_new_len;
    long long plan_revision;
    int plan_left_path;
    long long steps;
    int has_revision;
    long long revision;
    int has_join;
    double join0, join1;
    int has_old; /* _old: the path before a revision and its cache */
    PyObject *old_samples; /* list(path.samples) at before_revision */
    long long old_offset;
    Py_ssize_t old_n;
    SegCache old_cache;
    int join_off_path;
    int axis_stop;
    int joint_ramp; /* the path was straight at the trigger: final ramp per axis */
    int straight_start; /* the received path was one line at the trigger */
    int rest_start;     /* ... and its desired came to rest within the stop */
    int bent_ahead;     /* the joint-space ramp met a bend ahead of s */
    long long line_end; /* the sample the running line stop ends before; -1: none */
    /* ActiveConstraint objects by axis and kind, made once */
    PyObject **active;
    Py_ssize_t n_active;
} AliCore;

typedef struct {
    const double *acc_t, *jerk_t, *acc_c, *jerk_c;
    int final_stop;
} Lim;

static PathView
old_view(const AliCore *self)
{
    PathView v;
    v.samples = self->old_samples;
    v.len = PyList_GET_SIZE(self->old_samples);
    v.offset = self->old_offset;
    v.newest = self->old_offset + (long long)v.len - 1;
    v.revision = 0; /* a new DesiredPath */
    v.n = self->old_n;
    v.predicted = NULL;
    v.n_predicted = 0;
    v.share = 0.0; /* a new DesiredPath */
    v.jerk_share = 0.0;
    return v;
}

/* -- the curve ------------------------------------------------------------------------------ */

/* Ali._curve_point: position on the curve at s (the newest sample at and beyond s = k) */
static int
curve_point(SegCache *c, const PathView *p, double s, double *out)
{
    Py_ssize_t i, n = p->n;
    long long k = p->newest, m;
    const double *seg;
    double t;
    if (py_floor(s, &m) < 0) {
        return -1;
    }
    if (m >= k) {
        return read_sample(p, k, out);
    }
    seg = cache_get(c, p, m);
    if (seg == NULL) {
        return -1;
    }
    t = s - (double)m;
    for (i = 0; i < n; i++) {
        double a = seg[i], b = seg[n + i], cc = seg[2 * n + i], d = seg[3 * n + i],
               e = seg[4 * n + i], f = seg[5 * n + i];
        out[i] = a + t * (b + t * (cc + t * (d + t * (e + t * f))));
    }
    return 0;
}

/* Ali._curve_slope: first derivative of the curve [rad/sample] (from the left at s = k) */
static int
curve_slope(SegCache *c, const PathView *p, double s, double *out)
{
    Py_ssize_t i, n = p->n;
    long long k = p->newest, m;
    const double *seg;
    double t;
    if (k == 0) {
        for (i = 0; i < n; i++) {
            out[i] = 0.0;
        }
        return 0;
    }
    if (py_floor(s, &m) < 0) {
        return -1;
    }
    if (k - 1 < m) {
        m = k - 1;
    }
    seg = cache_get(c, p, m);
    if (seg == NULL) {
        return -1;
    }
    t = s - (double)m;
    for (i = 0; i < n; i++) {
        double b = seg[n + i], cc = seg[2 * n + i], d = seg[3 * n + i], e = seg[4 * n + i],
               f = seg[5 * n + i];
        out[i] = b + t * ((2.0 * cc) + t * ((3.0 * d) + t * ((4.0 * e) + (t * 5.0) * f)));
    }
    return 0;
}

/* Ali._bend: second derivative of the curve [rad/sample^2] */
static int
curve_bend(SegCache *c, const PathView *p, double s, double *out)
{
    Py_ssize_t i, n = p->n;
    long long k = p->newest, m;
    const double *seg;
    double t;
    if (k == 0) {
        for (i = 0; i < n; i++) {
            out[i] = 0.0;
        }
        return 0;
    }
    if (py_floor(s, &m) < 0) {
        return -1;
    }
    if (k - 1 < m) {
        m = k - 1;
    }
    seg = cache_get(c, p, m);
    if (seg == NULL) {
        return -1;
    }
    t = s - (double)m;
    for (i = 0; i < n; i++) {
        double cc = seg[2 * n + i], d = seg[3 * n + i], e = seg[4 * n + i], f = seg[5 * n + i];
        out[i] = (2.0 * cc) + t * ((6.0 * d) + t * ((12.0 * e) + (t * 20.0) * f));
    }
    return 0;
}

/* Ali._old_point: the old path (order 0) or its slope (1) at s, extrapolated past its end with
   its slope and bend there */
static int
old_point(AliCore *self, double s, int order, double *out)
{
    PathView old = old_view(self);
    Py_ssize_t i, n = old.n;
    double end = (double)old.newest;
    double d, slope[n], bend[n], at_end[n];
    if (s <= end) {
        return order == 0 ? curve_point(&self->old_cache, &old, s, out)
                          : curve_slope(&self->old_cache, &old, s, out);
    }
    d = s - end;
    if (curve_slope(&self->old_cache, &old, end, slope) < 0 ||
        curve_bend(&self->old_cache, &old, end, bend) < 0) {
        return -1;
    }
    if (order == 1) {
        for (i = 0; i < n; i++) {
            out[i] = slope[i] + bend[i] * d;
        }
        return 0;
    }
    if (curve_point(&self->old_cache, &old, end, at_end) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        out[i] = (at_end[i] + slope[i] * d) + ((0.5 * bend[i]) * d) * d;
    }
    return 0;
}

/* Ali._old_minus_new: old path minus corrected curve at s */
static int
old_minus_new(AliCore *self, const PathView *p, double s, double *out)
{
    Py_ssize_t i, n = p->n;
    double now[n];
    if (old_point(self, s, 0, out) < 0 || curve_point(&self->cache, p, s, now) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        out[i] = out[i] - now[i];
    }
    return 0;
}

/* Ali._old_minus_new_slope: its derivative with respect to s */
static int
old_minus_new_slope(AliCore *self, const PathView *p, double s, double *out)
{
    Py_ssize_t i, n = p->n;
    double now[n];
    if (old_point(self, s, 1, out) < 0 || curve_slope(&self->cache, p, s, now) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        out[i] = out[i] - now[i];
    }
    return 0;
}

/* Ali._point: position on the path at s, the curve blended from the old one after a revision */
static int
point(AliCore *self, const PathView *p, double s, double *out)
{
    Py_ssize_t i, n = p->n;
    if (curve_point(&self->cache, p, s, out) < 0) {
        return -1;
    }
    if (self->has_join && self->join0 <= s && s < self->join1) {
        double gap[n];
        double u = py_div(s - self->join0, self->join1 - self->join0);
        double w = 1.0 - ((u * u) * u) * (10.0 + u * (-15.0 + 6.0 * u)); /* 1 - smootherstep */
        if (old_minus_new(self, p, s, gap) < 0) {
            return -1;
        }
        for (i = 0; i < n; i++) {
            out[i] = out[i] + w * gap[i];
        }
    }
    return 0;
}

/* Ali._slope: first derivative of the path at s [rad/sample] (from the left at s = k) */
static int
path_slope(AliCore *self, const PathView *p, double s, double *out)
{
    Py_ssize_t i, n = p->n;
    if (curve_slope(&self->cache, p, s, out) < 0) {
        return -1;
    }
    if (self->has_join && self->join0 <= s && s < self->join1) {
        double gap[n], gap_slope[n];
        double length = self->join1 - self->join0;
        double u = py_div(s - self->join0, length);
        double w = 1.0 - ((u * u) * u) * (10.0 + u * (-15.0 + 6.0 * u));
        double dw = py_div((((-30.0 * u) * u) * (u - 1.0)) * (u - 1.0), length);
        if (old_minus_new(self, p, s, gap) < 0 || old_minus_new_slope(self, p, s, gap_slope) < 0) {
            return -1;
        }
        for (i = 0; i < n; i++) {
            out[i] = (out[i] + w * gap_slope[i]) + dw * gap[i];
        }
    }
    return 0;
}

/* -- the final stop of Section II-B (pathstop.final_stop) ----------------------------------- */

/* Eq. (7) settled on (6), as final_stop._steps_for_ratio: sets *positive to kappa > 0, *kd
   and *kd1 to float(kappa) and float(kappa + 1). Returns -1 with an exception. */
static int
steps_for_ratio(double ratio, int *positive, double *kd, double *kd1)
{
    if (ratio >= 0.0 && ratio < 1e18) {
        /* kappa < 1.5e9: (kappa + 2) * (kappa + 1) is exact in 64 bits, and its conversion to
           a double rounds as Python's int-to-float conversion does */
        long long kappa = (long long)ceil(-1.5 + sqrt(0.25 + 2.0 * ratio)); /* (7) */
        while (kappa > -1 && ratio <= (double)((kappa + 1) * kappa) / 2.0) {
            kappa -= 1;
        }
        while (ratio > (double)((kappa + 2) * (kappa + 1)) / 2.0) { /* (6) */
            kappa += 1;
        }
        *positive = kappa > 0;
        *kd = (double)kappa;
        *kd1 = (double)(kappa + 1);
        return 0;
    }
    /* very large, negative or NaN ratios: the Python function, for its exact ints and errors */
    {
        PyObject *r, *k, *one, *zero, *k1;
        if (PyErr_Occurred()) {
            return -1;
        }
        r = PyFloat_FromDouble(ratio);
        if (r == NULL) {
            return -1;
        }
        k = PyObject_CallOneArg(py_steps_for_ratio, r);
        Py_DECREF(r);
        if (k == NULL) {
            return -1;
        }
        one = PyLong_FromLong(1);
        k1 = one ? PyNumber_Add(k, one) : NULL;
        Py_XDECREF(one);
        if (k1 == NULL) {
            Py_DECREF(k);
            return -1;
        }
        zero = PyLong_FromLong(0);
        *positive = zero ? PyObject_RichCompareBool(k, zero, Py_GT) : -1; /* kappa > 0 */
        Py_XDECREF(zero);
        *kd = PyLong_AsDouble(k);
        *kd1 = PyLong_AsDouble(k1);
        Py_DECREF(k);
        Py_DECREF(k1);
        return (*positive < 0 || PyErr_Occurred()) ? -1 : 0;
    }
}

/* final_stop.reduced_acceleration_limit(v_prev, a_prev, abar, jbar): eqs. (7)-(10), one axis */
static double
reduced_acceleration_limit(double v_prev, double a_prev, double abar, double jbar)
{
    int positive;
    double kd, kd1, limit, ratio = py_div(fabs(v_prev), jbar);
    if (PyErr_Occurred()) {
        return NAN;
    }
    if (!(ratio >= 0.0 && ratio < 1e18)) {
        /* the Python function itself (the same arithmetic) for its exact ints and errors */
        PyObject *r = PyObject_CallFunction(py_reduced_limit, "dddd", v_prev, a_prev, abar, jbar);
        double out;
        if (r == NULL) {
            return NAN;
        }
        out = PyFloat_AsDouble(r);
        Py_DECREF(r);
        return out;
    }
    if (steps_for_ratio(ratio, &positive, &kd, &kd1) < 0) { /* (7), (8) */
        return NAN;
    }
    if (!positive) {
        return abar;
    }
    limit = fabs(v_prev) / kd1 + (kd / 2.0) * jbar; /* (9) */
    if (limit <= 0.0 || limit > abar) {
        return abar;
    }
    return py_max2(limit, fabs(a_prev) - jbar); /* (10) */
}

/* ali._eased(profile, a1, abar, jerk): eq. (10) with the whole jerk, on the profile of
   (7)-(9) */
static double
eased(double profile, double a1, double abar, double jerk)
{
    return profile >= abar ? profile : py_max2(profile, fabs(a1) - jerk);
}

/* ali._eased_limit(v1, a1, abar, jbar, jerk): (7)-(9) with jbar, (10) with the whole jerk */
static double
eased_acceleration_limit(double v1, double a1, double abar, double jbar, double jerk)
{
    return eased(reduced_acceleration_limit(v1, 0.0, abar, jbar), a1, abar, jerk);
}

static PyObject *tuple_of(const double *x, Py_ssize_t n);

/* final_stop.reduced_acceleration_limits(v_prev, a_prev, abar, jbar): eqs. (8)-(10), every
   axis with the kappa of (8); 0, or -1 with an exception set */
static int
reduced_acceleration_limits(const double *v_prev, const double *a_prev, const double *abar,
                            const double *jbar, Py_ssize_t n, double *out)
{
    Py_ssize_t i;
    int positive;
    double kd, kd1, half, ratio = -INFINITY;
    PyObject *r;
    for (i = 0; i < n; i++) {
        ratio = py_max2(ratio, py_div(fabs(v_prev[i]), jbar[i]));
    }
    if (PyErr_Occurred()) {
        return -1;
    }
    if (!(ratio >= 0.0 && ratio < 1e18)) {
        /* the Python function itself (the same arithmetic) for its exact ints and errors */
        PyObject *args[4];
        const double *rows[4] = {v_prev, a_prev, abar, jbar};
        int j;
        for (j = 0; j < 4; j++) {
            args[j] = tuple_of(rows[j], n);
            if (args[j] == NULL) {
                while (j-- > 0) {
                    Py_DECREF(args[j]);
                }
                return -1;
            }
        }
        r = PyObject_CallFunctionObjArgs(py_reduced_limits, args[0], args[1], args[2], args[3],
                                         NULL);
        for (j = 0; j < 4; j++) {
            Py_DECREF(args[j]);
        }
        if (r == NULL) {
            return -1;
        }
        i = read_vector(r, n, out, "reduced_acceleration_limits");
        Py_DECREF(r);
        return i < 0 ? -1 : 0;
    }
    if (steps_for_ratio(ratio, &positive, &kd, &kd1) < 0) { /* (8) */
        return -1;
    }
    if (!positive) {
        memcpy(out, abar, sizeof(double) * (size_t)n);
        return 0;
    }
    half = kd / 2.0;
    for (i = 0; i < n; i++) {
        double limit = fabs(v_prev[i]) / kd1 + half * jbar[i]; /* (9) */
        if (limit <= 0.0 || limit > abar[i]) {
            out[i] = abar[i];
        }
        else {
            out[i] = py_max2(limit, fabs(a_prev[i]) - jbar[i]); /* (10) */
        }
    }
    return 0;
}

/* -- the per-axis stop (pathstop.methods.axis_stop) ----------------------------------------- */

/* axis_stop._ramp_down_loss: velocity lost while decel ramps down to zero at jerk per step */
static double
ramp_down_loss(double decel, double jerk)
{
    double x;
    long long n;
    if (decel <= 0.0) {
        return 0.0;
    }
    x = py_div(decel, jerk);
    if (PyErr_Occurred()) {
        return NAN;
    }
    if (!(x > -BIG_INT && x < BIG_INT)) {
        PyObject *r = PyObject_CallFunction(py_ramp_down_loss, "dd", decel, jerk);
        double out;
        if (r == NULL) {
            return NAN;
        }
        out = PyFloat_AsDouble(r);
        Py_DECREF(r);
        return out;
    }
    n = (long long)ceil(x) - 1;
    return (double)n * decel - ((jerk * (double)n) * (double)(n + 1)) / 2.0;
}

/* axis_stop._axis_velocity: next velocity of one axis moving with v >= 0 */
static double
axis_velocity(double v, double a, double acc, double jerk)
{
    double decel, harder;
    if (v <= jerk && fabs(v + a) <= jerk && v <= acc) {
        return 0.0; /* 1. rest now */
    }
    decel = -a;
    harder = py_min2(decel + jerk, acc);
    if (harder > decel && v - harder >= ramp_down_loss(harder, jerk)) {
        return v - harder; /* 2. */
    }
    if (v - decel >= ramp_down_loss(decel, jerk)) {
        return v - decel; /* 3. */
    }
    return v - (decel - jerk); /* 4. */
}

/* -- the outcome ---------------------------------------------------------------------------- */

static PyObject *
active_constraint(AliCore *self, Py_ssize_t axis, int jerk)
{
    Py_ssize_t index = 2 * axis + (jerk ? 1 : 0);
    if (index >= self->n_active) {
        Py_ssize_t i, size = 2 * (axis + 1);
        PyObject **grown = PyMem_Realloc(self->active, sizeof(PyObject *) * (size_t)size);
        if (grown == NULL) {
            PyErr_NoMemory();
            return NULL;
        }
        for (i = self->n_active; i < size; i++) {
            grown[i] = NULL;
        }
        self->active = grown;
        self->n_active = size;
    }
    if (self->active[index] == NULL) {
        self->active[index] = PyObject_CallFunction(ActiveConstraint_type, "nO", axis,
                                                    jerk ? kind_jerk : kind_acc);
    }
    Py_XINCREF(self->active[index]);
    return self->active[index];
}

/* StepOutcome(q, s, active, iterations, feasible, on_path); steals active */
static PyObject *
make_outcome(const double *q, Py_ssize_t n, double s, PyObject *active, long iterations,
             int feasible, int on_path)
{
    Py_ssize_t i;
    PyObject *items[6], *out;
    if (PyErr_Occurred()) {
        Py_XDECREF(active);
        return NULL;
    }
    items[0] = PyList_New(n);
    if (items[0] == NULL) {
        Py_XDECREF(active);
        return NULL;
    }
    for (i = 0; i < n; i++) {
        PyObject *x = PyFloat_FromDouble(q[i]);
        if (x == NULL) {
            Py_DECREF(items[0]);
            Py_XDECREF(active);
            return NULL;
        }
        PyList_SET_ITEM(items[0], i, x);
    }
    items[1] = PyFloat_FromDouble(s);
    if (active == NULL) {
        active = Py_None;
        Py_INCREF(active);
    }
    items[2] = active;
    items[3] = PyLong_FromLong(iterations);
    items[4] = PyBool_FromLong(feasible);
    items[5] = PyBool_FromLong(on_path);
    if (items[1] == NULL || items[3] == NULL) {
        for (i = 0; i < 6; i++) {
            Py_XDECREF(items[i]);
        }
        return NULL;
    }
    if (outcome_fast_alloc) {
        /* what tuple.__new__(StepOutcome, items) does, without the intermediate tuple */
        PyTypeObject *type = (PyTypeObject *)StepOutcome_type;
        out = type->tp_alloc(type, 6);
        if (out == NULL) {
            for (i = 0; i < 6; i++) {
                Py_DECREF(items[i]);
            }
            return NULL;
        }
        for (i = 0; i < 6; i++) {
            PyTuple_SET_ITEM(out, i, items[i]);
        }
        return out;
    }
    out = PyObject_Vectorcall(StepOutcome_type, items, 6, NULL);
    for (i = 0; i < 6; i++) {
        Py_DECREF(items[i]);
    }
    return out;
}

/* -- pieces of a step ----------------------------------------------------------------------- */

typedef struct {
    double acc_lo, acc_hi, jerk_lo, jerk_hi;
    Py_ssize_t acc_axis, jerk_axis;
    int blocked; /* an axis that does not move along the path violates a bound */
} Range;

static inline double
range_lo(const Range *r)
{
    return py_max2(r->acc_lo, r->jerk_lo);
}

static inline double
range_hi(const Range *r)
{
    return py_min2(r->acc_hi, r->jerk_hi);
}

/* Ali._shift_range: shifts of s from the point q_at (slope `slope`) that keep eqs. (20), (21).
   Each axis bounds v_c(k) = q_i(s) - q_ci(k-1) to v1 +- abar and v1 + a1 +- jbar (target
   limits); linearised, these bound the shift of s. */
static Range
shift_range(const double *slope, const double *q_at, const double *q1, const double *v1,
            const double *a1, const Lim *lim, Py_ssize_t n)
{
    Range out = {-INFINITY, INFINITY, -INFINITY, INFINITY, 0, 0, 0};
    Py_ssize_t i;
    for (i = 0; i < n; i++) {
        double g = slope[i];
        double x = q_at[i] - q1[i];
        double v = v1[i], w = v1[i] + a1[i];
        double lo_a, hi_a, lo_j, hi_j;
        if (g == 0.0) {
            if (py_max2(v - lim->acc_t[i], w - lim->jerk_t[i]) > x ||
                py_min2(v + lim->acc_t[i], w + lim->jerk_t[i]) < x) {
                out.blocked = 1;
            }
            continue;
        }
        lo_a = ((v - lim->acc_t[i]) - x) / g;
        hi_a = ((v + lim->acc_t[i]) - x) / g;
        lo_j = ((w - lim->jerk_t[i]) - x) / g;
        hi_j = ((w + lim->jerk_t[i]) - x) / g;
        if (g < 0.0) {
            double t;
            t = lo_a;
            lo_a = hi_a;
            hi_a = t;
            t = lo_j;
            lo_j = hi_j;
            hi_j = t;
        }
        if (lo_a > out.acc_lo) {
            out.acc_lo = lo_a;
            out.acc_axis = i;
        }
        if (lo_j > out.jerk_lo) {
            out.jerk_lo = lo_j;
            out.jerk_axis = i;
        }
        out.acc_hi = py_min2(out.acc_hi, hi_a);
        out.jerk_hi = py_min2(out.jerk_hi, hi_j);
    }
    return out;
}

/* Ali._final_jerk: jerk in s [samples/step^3] that the final ramp of (5)-(10) plans with. The
   smallest upward capacity of the last capacity_window steps, no more than each axis' jerk
   limit through its slope over the rest of the stop, times final_share. Beyond the newest
   sample a desired trajectory within the limits steepens by at most |q''| d + jbar d^2 / 2
   and reserve A (d + 1) is planned with, the smaller of the two (reserve: beyond_reserve, or 0
   on a path straight at the trigger). */
static int
final_jerk(AliCore *self, const PathView *p, double jerk_up, double sigma1, double acc_s,
           double s1, double s_top, double reserve, int straight_ahead, const Lim *lim,
           double *result)
{
    Py_ssize_t i, n = p->n;
    int f;
    double jerk, capacity;
    if (self->n_capacities < self->capacity_window) {
        self->capacities[self->n_capacities++] = jerk_up;
    }
    else {
        memmove(self->capacities, self->capacities + 1,
                sizeof(double) * (size_t)(self->capacity_window - 1));
        self->capacities[self->capacity_window - 1] = jerk_up;
    }
    capacity = self->capacities[0]; /* min(self._capacities) */
    for (f = 1; f < self->n_capacities; f++) {
        capacity = py_min2(capacity, self->capacities[f]);
    }
    /* on a path still straight ahead with the joint-space ramp (straight_ahead), each axis' own
       final stop covers what the capacities guard against: the geometry alone bounds the ramp
       in s */
    jerk = straight_ahead ? INFINITY : capacity;
    if (jerk > 0.0 && acc_s > 0.0) {
        const double *jerk_t = lim->jerk_t;
        /* more than the rest of the stop needs (reach_margin times the length of a stop whose
           deceleration peaks at acc_s or, where the jerk reaches no more, at sqrt(sigma1 J)) */
        double peak = py_min2(acc_s, py_sqrt(sigma1 * jerk));
        /* (a path straight at the trigger may turn back along itself: there its own floor and
           credit) */
        double floor = self->straight_start ? self->straight_reach_floor : self->reach_floor;
        double credit =
            self->straight_start ? self->straight_arrival_credit : self->arrival_credit;
        double steps = peak > 0.0 ? (py_div(sigma1, peak) + py_div(peak, jerk)) + floor : 0.0;
        double reach = (self->reach_margin * sigma1) * steps;
        /* samples that arrive while the robot gets there (arrival_credit of the steps) */
        double beyond = py_max2(((s1 + reach) - s_top) - credit * steps, 0.0);
        for (f = 0; f < self->n_fractions; f++) {
            double fraction = self->fractions[f];
            double slopes[n];
            if (path_slope(self, p, py_min2(s1 + fraction * reach, s_top), slopes) < 0) {
                return -1;
            }
            if (fraction == 1.0 && beyond > 0.0) {
                double bends[n];
                if (curve_bend(&self->cache, p, s_top, bends) < 0) {
                    return -1;
                }
                for (i = 0; i < n; i++) {
                    double by_jerk =
                        fabs(bends[i]) * beyond + ((0.5 * jerk_t[i]) * beyond) * beyond;
                    double by_acc = (reserve * lim->acc_c[i]) * (beyond + 1.0);
                    slopes[i] = fabs(slopes[i]) + py_min2(by_jerk, by_acc);
                }
            }
            for (i = 0; i < n; i++) {
                if (slopes[i] != 0.0) {
                    jerk = py_min2(jerk, jerk_t[i] / fabs(slopes[i]));
                }
            }
        }
    }
    if (jerk == INFINITY) {
        jerk = capacity; /* no slope anywhere: nothing but the capacities to go by */
    }
    *result = jerk * self->final_share;
    return 0;
}

/* Ali._violation: largest excess over a check limit at s, in units of that limit (<= 0:
   feasible); the command at s into q */
static int
violation(AliCore *self, const PathView *p, double s, double s1, const double *q1,
          const double *v1, const double *a1, const Lim *lim, double *worst, double *q)
{
    Py_ssize_t i, n = p->n;
    double w = -INFINITY;
    if (s == s1) {
        memcpy(q, q1, sizeof(double) * (size_t)n);
    }
    else if (point(self, p, s, q) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        double acc = (q[i] - q1[i]) - v1[i];
        w = py_max3(w, py_div(fabs(acc), lim->acc_c[i]) - 1.0,
                    py_div(fabs(acc - a1[i]), lim->jerk_c[i]) - 1.0);
    }
    *worst = w;
    return 0;
}

/* `shortest` of Ali._braking_plan with Python ints, for n beyond 64-bit floats' exact range:
   n * sigma - decel * n * (n + 1) / 2.0 - half * n * (n + 1) * (n + 2) / 3.0 */
static double
shortest_with_python_ints(double x, double sigma, double decel, double half)
{
    PyObject *v[20]; /* every new reference, in order; a NULL ends the computation */
    int k = 0;
    double out = NAN;
#define PUSH(expr)                                                                             \
    do {                                                                                       \
        PyObject *made_ = (expr);                                                              \
        if (made_ == NULL) goto done;                                                          \
        v[k++] = made_;                                                                        \
    } while (0)
    if (PyErr_Occurred()) {
        return NAN;
    }
    PUSH(PyLong_FromDouble(x));             /* 0: n = int(x), truncated */
    PUSH(PyLong_FromLong(1));               /* 1 */
    PUSH(PyLong_FromLong(2));               /* 2 */
    PUSH(PyNumber_Add(v[0], v[1]));         /* 3: n + 1 */
    PUSH(PyNumber_Add(v[0], v[2]));         /* 4: n + 2 */
    PUSH(PyFloat_FromDouble(sigma));        /* 5 */
    PUSH(PyFloat_FromDouble(decel));        /* 6 */
    PUSH(PyFloat_FromDouble(half));         /* 7 */
    PUSH(PyFloat_FromDouble(2.0));          /* 8 */
    PUSH(PyFloat_FromDouble(3.0));          /* 9 */
    PUSH(PyNumber_Multiply(v[0], v[5]));    /* 10: n * sigma */
    PUSH(PyNumber_Multiply(v[6], v[0]));    /* 11: decel * n */
    PUSH(PyNumber_Multiply(v[11], v[3]));   /* 12: ... * (n + 1) */
    PUSH(PyNumber_TrueDivide(v[12], v[8])); /* 13: ... / 2.0 */
    PUSH(PyNumber_Multiply(v[7], v[0]));    /* 14: half * n */
    PUSH(PyNumber_Multiply(v[14], v[3]));   /* 15: ... * (n + 1) */
    PUSH(PyNumber_Multiply(v[15], v[4]));   /* 16: ... * (n + 2) */
    PUSH(PyNumber_TrueDivide(v[16], v[9])); /* 17: ... / 3.0 */
    PUSH(PyNumber_Subtract(v[10], v[13]));  /* 18 */
    PUSH(PyNumber_Subtract(v[18], v[17]));  /* 19 */
    out = PyFloat_AsDouble(v[19]);
done:
    while (k > 0) {
        Py_DECREF(v[--k]);
    }
#undef PUSH
    return out;
}

/* Ali._braking_plan: path parameters of a scalar final stop after step s0, each step checked
   exactly, into self->plan_new. Returns 1 for a plan, 0 for None, -1 with an exception.

   The stop is the one-axis final stop of Section II-B in s with constant limits acc_s and
   jerk_s, from the state s(k) = s0, s(k-1) = s1, s(k-2) = s2: the s of the steps after this one
   up to standstill, or None if a step leaves the received path or exceeds a check limit. The
   checks use the arithmetic of a later step exactly, so following the plan passes them. */
static int
braking_plan(AliCore *self, const PathView *p, double s0, const double *q0, double s1, double s2,
             const double *q1, const double *v1, double acc_s, double jerk_s, const Lim *lim)
{
    Py_ssize_t i, n = p->n, len = 0;
    double s_top = (double)p->newest;
    double sigma = s0 - s1, decel = py_max2((s1 - s2) - (s0 - s1), 0.0);
    double sa, sb, sc, jerk_most;
    int step, broke = 0;
    self->plan_left_path = 0;
    self->plan_new_len = 0;
    /* the scalar stop first: cheap, and most plans early in a stop leave the received path.
       Before it, a lower bound on its length in closed form: the deceleration grows by at most
       jerk_s per step, so sigma_i >= sigma - i decel - jerk_s i (i + 1) / 2 */
    if (sigma > 0.0 && jerk_s > 0.0) {
        double half = 0.5 * jerk_s;
        double root = py_sqrt(py_pow(decel + half, 2.0) + (4.0 * half) * sigma);
        double x = py_div(root - (decel + half), jerk_s); /* steps while the bound stays > 0 */
        double shortest;
        if (isnan(x)) {
            set_error(PyExc_ValueError, "cannot convert float NaN to integer");
        }
        else if (isinf(x)) {
            set_error(PyExc_OverflowError, "cannot convert float infinity to integer");
        }
        if (PyErr_Occurred()) {
            return -1;
        }
        if (x > -9007199254740992.0 && x < 9007199254740992.0) { /* |x| < 2**53 */
            long long nn = (long long)x;                          /* int() truncates */
            double d = (double)nn;
            shortest = (d * sigma - ((decel * d) * (double)(nn + 1)) / 2.0) -
                       (((half * d) * (double)(nn + 1)) * (double)(nn + 2)) / 3.0;
        }
        else {
            shortest = shortest_with_python_ints(x, sigma, decel, half);
            if (PyErr_Occurred()) {
                return -1;
            }
        }
        if (s0 + shortest > s_top) {
            self->plan_left_path = 1;
            return 0;
        }
        /* where the deceleration reaches its cap max(acc_s, decel) within those steps, the
           same bound with the cap, summed step by step, is tighter */
        {
            double cap = py_max2(acc_s, decel);
            if (decel + x * jerk_s > cap) {
                double lo = sigma, d = decel, dist = 0.0;
                int m;
                for (m = 0; m < self->plan_max_steps; m++) { /* no longer than the stop itself */
                    d = py_min2(d + jerk_s, cap);
                    lo -= d;
                    if (lo <= 0.0) {
                        break;
                    }
                    dist += lo;
                    if (s0 + dist > s_top) {
                        self->plan_left_path = 1;
                        return 0;
                    }
                }
            }
        }
    }
    sa = s0;
    sb = s1;
    sc = s2;
    /* a step may take up to the whole jerk of which the ramp plans final_share (the stop of
       (7)-(10) ends with a step of exactly its jerk, in floats often a rounding more); the
       exact check decides */
    jerk_most = jerk_s / self->final_share;
    /* each step is checked on the curve as soon as it is planned, with the arithmetic of the
       later steps: most plans that fail do so at their first steps, and the scalar stop after
       them need not be simulated */
    {
        double qa[n], va[n], aa[n], qn[n];
        for (i = 0; i < n; i++) {
            qa[i] = q0[i];
            va[i] = q0[i] - q1[i];
            aa[i] = va[i] - v1[i];
        }
        for (step = 0; step < self->plan_max_steps; step++) {
            double alpha, acc_plan, sigma_next, sn;
            sigma = sa - sb;
            alpha = sigma - (sb - sc);
            if (sigma == 0.0 && alpha == 0.0) {
                broke = 1;
                break;
            }
            acc_plan = reduced_acceleration_limit(sigma, alpha, acc_s, jerk_s); /* (7)-(10) */
            if (PyErr_Occurred()) {
                return -1;
            }
            sigma_next = py_max3(sigma - acc_plan, (sigma + alpha) - jerk_s, 0.0); /* (13), (14) */
            sn = sa + sigma_next;
            if (sigma_next > (sigma + alpha) + jerk_most) {
                return 0;
            }
            if (sn > s_top) {
                self->plan_left_path = 1;
                return 0;
            }
            if (sn == sa) {
                memcpy(qn, qa, sizeof(double) * (size_t)n);
            }
            else if (point(self, p, sn, qn) < 0) {
                return -1;
            }
            for (i = 0; i < n; i++) {
                double acc = (qn[i] - qa[i]) - va[i];
                if (fabs(acc) > lim->acc_c[i] || fabs(acc - aa[i]) > lim->jerk_c[i]) {
                    return 0;
                }
            }
            for (i = 0; i < n; i++) {
                double vn = qn[i] - qa[i];
                aa[i] = vn - va[i];
                va[i] = vn;
                qa[i] = qn[i];
            }
            self->plan_new[len++] = sn;
            sc = sb;
            sb = sa;
            sa = sn;
        }
    }
    if (!broke) {
        return 0;
    }
    self->plan_new_len = len;
    return 1;
}

/* adopt the plan in plan_new: ``self._plan = new_plan or None`` */
static void
adopt_plan(AliCore *self)
{
    double *t = self->plan;
    self->plan = self->plan_new;
    self->plan_new = t;
    self->plan_start = 0;
    self->plan_len = self->plan_new_len;
    self->plan_new_len = 0;
}

static inline int
has_plan(const AliCore *self)
{
    return self->plan_start < self->plan_len;
}

static inline void
drop_plan(AliCore *self)
{
    self->plan_start = self->plan_len = 0;
}

/* Ali._follow: take the next step of the checked plan (the plan in effect is self->plan) */
static int
follow(AliCore *self, const PathView *p, double s1, const double *q1, double *s, double *q)
{
    *s = self->plan[self->plan_start];
    self->plan_start += 1; /* plan[1:] or None */
    if (*s == s1) {
        memcpy(q, q1, sizeof(double) * (size_t)p->n);
        return 0;
    }
    return point(self, p, *s, q);
}

/* Ali._stops_here: 1 if standstill in this step, and holding it, are within the limits */
static int
stops_here(AliCore *self, const PathView *p, double s1, double s2, const double *q1,
           const double *v1, const double *a1, const Lim *lim)
{
    Py_ssize_t i, n = p->n;
    double worst, q[n];
    int r;
    for (i = 0; i < n; i++) {
        /* v_c(k) = 0 gives a = -v1, j = -v1 - a1 */
        if (fabs(v1[i]) > lim->acc_c[i] || fabs(v1[i] + a1[i]) > lim->jerk_c[i]) {
            return 0;
        }
    }
    if (violation(self, p, s1, s1, q1, v1, a1, lim, &worst, q) < 0) {
        return -1;
    }
    if (worst > 0.0) {
        return 0;
    }
    r = braking_plan(self, p, s1, q1, s1, s2, q1, v1, 1.0, 1.0, lim);
    if (r < 0) {
        return -1;
    }
    return r == 1 && self->plan_new_len == 1 && self->plan_new[0] == s1; /* == [s1] */
}

/* Ali._settle: the planned s if it passes the check, else the nearest that does, else the
   least bad. Sets *s, q, *feasible, *iterations. */
static int
settle(AliCore *self, const PathView *p, double s_plan, double s1, const double *q1,
       const double *v1, const double *a1, const Lim *lim, double *s_out, double *q_out,
       int *feasible, long *iterations_out)
{
    Py_ssize_t n = p->n;
    double g, q[n], best_q[n], best_g, best_s, s, s_top, span;
    int pass, passes;
    double previous[2];
    long iterations;
    int it, j, side_index;
    if (violation(self, p, s_plan, s1, q1, v1, a1, lim, &g, q) < 0) {
        return -1;
    }
    if (g <= 0.0) {
        *s_out = s_plan;
        memcpy(q_out, q, sizeof(double) * (size_t)n);
        *feasible = 1;
        *iterations_out = 1;
        return 0;
    }
    iterations = 1;
    s_top = (double)p->newest;
    best_g = g;
    best_s = s_plan;
    memcpy(best_q, q, sizeof(double) * (size_t)n);
    /* Newton steps: re-linearise at s and move to the nearest point of the feasible range,
       nudged inward */
    s = s_plan;
    for (it = 0; it < self->newton_steps; it++) {
        double slope[n], delta;
        Range shift;
        if (path_slope(self, p, s, slope) < 0) {
            return -1;
        }
        shift = shift_range(slope, q, q1, v1, a1, lim, n);
        if (shift.blocked || range_lo(&shift) > range_hi(&shift)) {
            break;
        }
        if (range_lo(&shift) > 0.0) {
            delta = range_lo(&shift) + 1e-3 * (range_hi(&shift) - range_lo(&shift));
        }
        else if (range_hi(&shift) < 0.0) {
            delta = range_hi(&shift) - 1e-3 * (range_hi(&shift) - range_lo(&shift));
        }
        else {
            delta = 0.0;
        }
        s = py_min2(py_max2(s + delta, s1), s_top);
        iterations += 1;
        if (violation(self, p, s, s1, q1, v1, a1, lim, &g, q) < 0) {
            return -1;
        }
        if (g <= 0.0) {
            *s_out = s;
            memcpy(q_out, q, sizeof(double) * (size_t)n);
            *feasible = 1;
            *iterations_out = iterations;
            return 0;
        }
        if (g < best_g) {
            best_g = g;
            best_s = s;
            memcpy(best_q, q, sizeof(double) * (size_t)n);
        }
    }
    /* a search on both sides of the plan, then bisection toward it; then, if wide_search,
       over the whole range from s1 to the newest sample (where the desired slows down, the
       only steps within the limits may be well ahead of a plan that brakes) */
    span = py_max2(2.0 * (s_plan - s1), 1e-6);
    passes = self->wide_search && s_plan + span < s_top ? 2 : 1;
    for (pass = 0; pass < passes; pass++) {
        double up = pass == 0 ? span : s_top - s_plan;
        double down = pass == 0 ? span : s_plan - s1;
        previous[0] = s_plan; /* side +1.0 */
        previous[1] = s_plan; /* side -1.0 */
        for (j = 1; j <= self->search_points; j++) {
            for (side_index = 0; side_index < 2; side_index++) {
                double side = side_index == 0 ? 1.0 : -1.0;
                double width = side_index == 0 ? up : down;
                s = s_plan + ((side * width) * (double)j) / (double)self->search_points;
                if (s < s1 || s > s_top) {
                    continue;
                }
                iterations += 1;
                if (violation(self, p, s, s1, q1, v1, a1, lim, &g, q) < 0) {
                    return -1;
                }
                if (g < best_g) {
                    best_g = g;
                    best_s = s;
                    memcpy(best_q, q, sizeof(double) * (size_t)n);
                }
                if (g <= 0.0) {
                    double lo = previous[side_index], hi = s, q_hi[n], q_mid[n];
                    int b;
                    memcpy(q_hi, q, sizeof(double) * (size_t)n);
                    for (b = 0; b < 30; b++) {
                        double mid = 0.5 * (lo + hi), g_mid;
                        iterations += 1;
                        if (violation(self, p, mid, s1, q1, v1, a1, lim, &g_mid, q_mid) < 0) {
                            return -1;
                        }
                        if (g_mid <= 0.0) {
                            hi = mid;
                            memcpy(q_hi, q_mid, sizeof(double) * (size_t)n);
                        }
                        else {
                            lo = mid;
                        }
                    }
                    *s_out = hi;
                    memcpy(q_out, q_hi, sizeof(double) * (size_t)n);
                    *feasible = 1;
                    *iterations_out = iterations;
                    return 0;
                }
                previous[side_index] = s;
            }
        }
    }
    *s_out = best_s;
    memcpy(q_out, best_q, sizeof(double) * (size_t)n);
    *feasible = 0;
    *iterations_out = iterations;
    return 0;
}

/* Ali._start_join: after a revision, join the command smoothly onto the corrected curve: the
   path becomes w(s) old(s) + (1 - w(s)) new(s), w a smootherstep falling from 1 to 0 until the
   next sample but one, or later for a correction too large to reach that soon within the
   limits (the steps on such a longer join are reported as off the path). */
static int
start_join(AliCore *self, const PathView *p, double s1, const Lim *lim)
{
    Py_ssize_t i, n = p->n;
    double gap[n], sigma, nominal, length;
    long long m, f1, last;
    int any = 0;
    self->revision = p->revision;
    drop_plan(self);
    self->line_end = -1;
    if (!self->has_hist || !self->has_old) {
        self->has_join = 0;
        return 0;
    }
    /* the size of the correction: old minus new at the command and at the received samples */
    if (old_minus_new(self, p, s1, gap) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        gap[i] = fabs(gap[i]);
    }
    if (py_floor(s1, &f1) < 0) {
        return -1;
    }
    {
        PathView old = old_view(self);
        double a[n], b[n];
        last = old.newest < p->newest ? old.newest : p->newest;
        for (m = f1 + 1; m < last + 1; m++) {
            if (read_sample(&old, m, a) < 0 || read_sample(p, m, b) < 0) {
                return -1;
            }
            for (i = 0; i < n; i++) {
                gap[i] = py_max2(gap[i], fabs(a[i] - b[i]));
            }
        }
    }
    for (i = 0; i < n; i++) {
        if (gap[i] != 0.0) {
            any = 1;
        }
    }
    if (!any) {
        self->has_join = 0;
        return 0;
    }
    /* long enough that the join alone uses at most join_share of each axis' limits at the
       current speed: over L samples the smootherstep's second and third derivatives reach
       5.78 / L^2 and 60 / L^3 */
    sigma = py_max2(self->s_hist[0] - self->s_hist[1], 1e-3);
    nominal = (double)(f1 + 2) - s1;
    length = nominal;
    for (i = 0; i < n; i++) {
        double share = self->join_share, e = gap[i];
        length = py_max3(
            length, sigma * py_sqrt(py_div(5.78 * fabs(e), share * lim->acc_t[i])),
            sigma * py_pow(py_div(60.0 * fabs(e), share * lim->jerk_t[i]), 1.0 / 3.0));
    }
    if (PyErr_Occurred()) {
        return -1;
    }
    self->has_join = 1;
    self->join0 = s1;
    self->join1 = s1 + length;
    self->join_off_path = length > nominal;
    return 0;
}

/* axis_stop_velocities for one axis: the rule, then clamped into the range both limits allow */
static double
axis_stop_velocity(double v, double a, double acc, double jerk)
{
    double velocity, lo, hi;
    /* the direction of motion; at v = 0 the one the acceleration came from */
    if (v > 0.0 || (v == 0.0 && a <= 0.0)) {
        velocity = axis_velocity(v, a, acc, jerk);
    }
    else {
        velocity = -axis_velocity(-v, -a, acc, jerk);
    }
    lo = py_max2(v - acc, (v + a) - jerk); /* (20), (21) for one axis */
    hi = py_min2(v + acc, (v + a) + jerk);
    return py_min2(py_max2(velocity, lo), hi); /* a no-op from a state within the limits */
}

/* Ali._axis_step: a step of the per-axis stop of pathstop.methods.axis_stop, off the path */
static PyObject *
axis_step(const double *q1, const double *v1, const double *a1, double s1, const Lim *lim,
          Py_ssize_t n)
{
    Py_ssize_t i;
    double q[n];
    for (i = 0; i < n; i++) {
        q[i] = q1[i] + axis_stop_velocity(v1[i], a1[i], lim->acc_t[i], lim->jerk_t[i]);
    }
    return make_outcome(q, n, s1, NULL, 1, 1, 0);
}

/* -- one step ------------------------------------------------------------------------------- */

static inline int
on_path_at(const AliCore *self, double s)
{
    return !(self->has_join && self->join_off_path && s < self->join1);
}

static int
ensure_capacity(AliCore *self)
{
    if (self->capacities == NULL) {
        self->capacities = PyMem_Malloc(sizeof(double) * (size_t)self->capacity_window);
        self->plan = PyMem_Malloc(sizeof(double) * (size_t)(self->plan_max_steps + 1));
        self->plan_new = PyMem_Malloc(sizeof(double) * (size_t)(self->plan_max_steps + 1));
        if (self->capacities == NULL || self->plan == NULL || self->plan_new == NULL) {
            PyErr_NoMemory();
            return -1;
        }
    }
    return 0;
}

/* the deepest check viable_on takes: its predicted samples live on the stack */
#define MAX_VIABLE_DEPTH 64

/* one extrapolation of Ali._viable: 1 if depth steps after s pass the check with the limits
   kept (viable_margin already taken off), on the path continued by as many samples, each the
   quadratic through the last three (the cubic through the last four if cubic; the segments to
   predicted samples are forgotten after) */
static int
viable_on(AliCore *self, const PathView *p, double s, const double *q, double s1,
          const double *q1, const double *v1, const Lim *kept, int cubic, int depth)
{
    Py_ssize_t i, n = p->n;
    long long k = p->newest, j;
    double a[n], b[n], c[n], e[n], rows[depth * n], v[n], acc[n], s_out, q_out[n];
    double s_prev = s1, q_prev[n], v_prev[n], q_cur[n];
    int feasible = 1, r = 0, d;
    long iterations;
    PathView ext;
    if (k - (cubic ? 3 : 2) < p->offset) {
        return 1;
    }
    if (read_sample(p, k, a) < 0 || read_sample(p, k - 1, b) < 0 || read_sample(p, k - 2, c) < 0 ||
        (cubic && read_sample(p, k - 3, e) < 0)) {
        return -1;
    }
    memcpy(q_prev, q1, sizeof(double) * (size_t)n);
    memcpy(v_prev, v1, sizeof(double) * (size_t)n);
    memcpy(q_cur, q, sizeof(double) * (size_t)n);
    ext = *p;
    ext.predicted = rows;
    ext.n_predicted = 0;
    for (d = 0; d < depth; d++) {
        double *row = rows + d * n;
        for (i = 0; i < n; i++) {
            if (cubic) {
                row[i] = (((4.0 * a[i]) - (6.0 * b[i])) + (4.0 * c[i])) - e[i];
                e[i] = c[i];
            }
            else {
                row[i] = ((3.0 * a[i]) - (3.0 * b[i])) + c[i];
            }
            c[i] = b[i];
            b[i] = a[i];
            a[i] = row[i];
            v[i] = q_cur[i] - q_prev[i];
            acc[i] = v[i] - v_prev[i];
        }
        ext.len += 1;
        ext.newest += 1;
        ext.n_predicted += 1;
        r = settle(self, &ext, s + (s - s_prev), s, q_cur, v, acc, kept, &s_out, q_out,
                   &feasible, &iterations);
        if (r < 0 || !feasible) {
            break;
        }
        s_prev = s;
        s = s_out;
        memcpy(q_prev, q_cur, sizeof(double) * (size_t)n);
        memcpy(v_prev, v, sizeof(double) * (size_t)n);
        memcpy(q_cur, q_out, sizeof(double) * (size_t)n);
    }
    for (j = 0; j < ext.n_predicted; j++) {
        cache_forget(&self->cache, k + j);
    }
    return r < 0 ? -1 : feasible;
}

/* Ali._viable: viable_on the quadratic extrapolation, viable_depth steps (at least 1), then
   on the cubic one, viable_cubic_depth steps (0: not), with viable_margin of each limit kept
   free in both */
static int
viable(AliCore *self, const PathView *p, double s, const double *q, double s1, const double *q1,
       const double *v1, const Lim *lim)
{
    Py_ssize_t i, n = p->n;
    double acc_t[n], jerk_t[n], acc_c[n], jerk_c[n];
    Lim kept = *lim;
    int r;
    if (self->viable_margin > 0.0) {
        double keep = 1.0 - self->viable_margin;
        for (i = 0; i < n; i++) {
            acc_t[i] = lim->acc_t[i] * keep;
            jerk_t[i] = lim->jerk_t[i] * keep;
            acc_c[i] = lim->acc_c[i] * keep;
            jerk_c[i] = lim->jerk_c[i] * keep;
        }
        kept.acc_t = acc_t;
        kept.jerk_t = jerk_t;
        kept.acc_c = acc_c;
        kept.jerk_c = jerk_c;
    }
    r = viable_on(self, p, s, q, s1, q1, v1, &kept, 0,
                  self->viable_depth > 1 ? self->viable_depth : 1);
    if (r <= 0 || self->viable_cubic_depth < 1) {
        return r;
    }
    return viable_on(self, p, s, q, s1, q1, v1, &kept, 1, self->viable_cubic_depth);
}

/* Ali._rescue: the first of rescue_points steps braking less than s, then of the shares 2^-j of
   that interval up to rescue_halvings, that passes the check and viable(); s itself if none
   does (*s and q are updated in place) */
static int
rescue(AliCore *self, const PathView *p, double *s, double *q, double s1, const double *q1,
       const double *v1, const double *a1, const Lim *lim)
{
    Py_ssize_t n = p->n;
    double s_hi = py_min2((double)p->newest, s1 + 2.0 * (*s - s1));
    double s_try, share, g, q_try[n];
    int j, r, first = 0, halvings, count = self->rescue_points;
    while (count > 0 && (1LL << first) < count) {
        first++; /* (count - 1).bit_length() */
    }
    /* shares j / count, then 2^-j from the first at or below 1 / count (a corridor narrower
       than the points' spacing) up to 2^-rescue_halvings; none where that is coarser */
    halvings = count > 0 && self->rescue_halvings >= first ? self->rescue_halvings - first + 1 : 0;
    for (j = 1; j <= count + halvings; j++) {
        if (j <= count) {
            s_try = *s + ((s_hi - *s) * (double)j) / (double)count;
        }
        else {
            share = ldexp(1.0, -(first + (j - count - 1)));
            s_try = *s + (s_hi - *s) * share;
        }
        if (violation(self, p, s_try, s1, q1, v1, a1, lim, &g, q_try) < 0) {
            return -1;
        }
        if (g <= 0.0) {
            r = viable(self, p, s_try, q_try, s1, q1, v1, lim);
            if (r < 0) {
                return -1;
            }
            if (r) {
                *s = s_try;
                memcpy(q, q_try, sizeof(double) * (size_t)n);
                return 0;
            }
        }
    }
    return 0;
}

/* ali._along_across: the component of row along the unit vector unit (*along), and the norm
   of the rest (returned) */
static double
along_across(const double *row, const double *unit, Py_ssize_t n, double *along)
{
    Py_ssize_t i;
    double a = 0.0, across = 0.0;
    for (i = 0; i < n; i++) {
        a += row[i] * unit[i];
    }
    for (i = 0; i < n; i++) {
        double x = row[i] - a * unit[i];
        across += x * x;
    }
    *along = a;
    return py_sqrt(across);
}

/* pathstop.methods.ali.method._ROUNDING: the rounding of the samples, relative to the largest joint
   value, within which a sample counts as on a line */
#define ROUNDING (64.0 * 0x1p-52)

/* Ali._straight: the received curve from a few samples behind s1 to sample `last` lies on one
   line (1), or not (0); -1 with an exception set */
static int
straight(AliCore *self, const PathView *p, double s1, long long last)
{
    Py_ssize_t i, n = p->n;
    long long k = last, first, m;
    double base[n], row[n], unit[n], norm = 0.0, tolerance, size = 0.0;
    if (py_floor(s1, &first) < 0) {
        return -1;
    }
    first -= 3;
    if (first < p->offset) {
        first = p->offset;
    }
    if (read_sample(p, first, base) < 0 || read_sample(p, k, row) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        size = py_max2(size, py_max2(fabs(base[i]), fabs(row[i])));
        row[i] = row[i] - base[i];
        norm += row[i] * row[i];
    }
    norm = py_sqrt(norm);
    if (norm == 0.0) {
        return PyErr_Occurred() ? -1 : 0;
    }
    for (i = 0; i < n; i++) {
        unit[i] = py_div(row[i], norm);
    }
    tolerance = py_div(self->straight_tolerance * norm, (double)(k - first));
    if (tolerance >= 0.0) {
        /* or their rounding (Ali's _ROUNDING times the largest joint value of the two) */
        tolerance = py_max2(tolerance, ROUNDING * size);
    }
    /* the samples between, then the slope and the bend at the last sample */
    for (m = first + 1; m <= k + 1; m++) {
        double along;
        if (m < k) {
            if (read_sample(p, m, row) < 0) {
                return -1;
            }
            for (i = 0; i < n; i++) {
                row[i] = row[i] - base[i];
            }
        }
        else if ((m == k ? path_slope(self, p, (double)k, row)
                         : curve_bend(&self->cache, p, (double)k, row)) < 0) {
            return -1;
        }
        if (along_across(row, unit, n, &along) > tolerance) {
            return PyErr_Occurred() ? -1 : 0;
        }
    }
    return PyErr_Occurred() ? -1 : 1;
}

/* _own_stop_distance: distance to rest of one axis' stop by (7)-(10) from speed > 0 and acc
   (inf after more than most steps, or where it is no stop within jbar) */
static double
own_stop_distance(double speed, double acc, double abar, double jbar, int most)
{
    double distance = 0.0, most_jerk = jbar * (1.0 + 1e-6);
    int step;
    for (step = 0; step < most; step++) {
        double decel = reduced_acceleration_limit(speed, acc, abar, jbar); /* (7)-(10) */
        double speed_next = py_max2(speed + py_max2(-decel, acc - jbar), 0.0); /* (13), (14) */
        double acc_next = speed_next - speed;
        if (acc_next - acc > most_jerk) {
            return INFINITY; /* ahead of the profile: no stop within the jerk */
        }
        acc = acc_next;
        speed = speed_next;
        distance += speed;
        if (speed == 0.0) {
            return -acc <= most_jerk ? distance : INFINITY;
        }
    }
    return INFINITY;
}

/* _least_distance_to_turn: the least distance an axis at speed > 0 and acc travels before its
   velocity changes sign, its jerk within jbar and its acceleration within abar (INFINITY:
   none) */
static double
least_distance_to_turn(double speed, double acc, double jbar, int most, double abar)
{
    double distance = 0.0;
    int step;
    for (step = 0; step < most; step++) {
        acc = py_max2(acc - jbar, -abar);
        speed += acc;
        if (speed <= 0.0) {
            return distance;
        }
        distance += speed;
    }
    return INFINITY;
}

/* Ali._rooms_to_turn: each moving axis' distance along its velocity to where the desired
   could turn back (room[i]; sign[i] 0 for an axis at rest); 0 if fewer than three samples are
   received or the desired no longer moves along some axis' velocity, -1 on an error */
static int
rooms_to_turn(AliCore *self, const PathView *p, const double *q1, const double *v1,
              const Lim *lim, double *sign, double *room)
{
    Py_ssize_t n = p->n, i;
    long long k = p->newest;
    double q_k[n], q_k1[n], q_k2[n];
    if (k - 2 < p->offset) {
        return 0;
    }
    if (read_sample(p, k, q_k) < 0 || read_sample(p, k - 1, q_k1) < 0 ||
        read_sample(p, k - 2, q_k2) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        double v = v1[i], v_d, a_d, desired;
        sign[i] = 0.0;
        if (v == 0.0) {
            continue;
        }
        sign[i] = v > 0.0 ? 1.0 : -1.0;
        v_d = sign[i] * (q_k[i] - q_k1[i]);
        a_d = v_d - sign[i] * (q_k1[i] - q_k2[i]);
        if (v_d <= 0.0) {
            return 0;
        }
        /* the desired's jerk: at least the limit itself for any margin, with the tolerance of
           a limit check (jerk_c / jerk_t = (1 - m) / (1 - 2 m) >= 1 / (1 - m)) */
        desired = least_distance_to_turn(
            v_d, a_d, lim->jerk_c[i] * py_div(lim->jerk_c[i], lim->jerk_t[i]) * (1.0 + 1e-6),
            self->plan_max_steps, INFINITY);
        if (PyErr_Occurred()) {
            return -1;
        }
        room[i] = sign[i] * (q_k[i] - q1[i]) + desired;
    }
    return 1;
}

/* Ali._stop_ends_before_rest: every axis' own stop (halt: its soonest halt, braking with its
   whole jerk within its acceleration limit) ends within rest_stop_share of the least distance
   the desired travels before it could turn back; -1 on an error */
static int
stop_ends_before_rest(AliCore *self, const PathView *p, const double *q1, const double *v1,
                      const double *a1, const Lim *lim, int halt)
{
    Py_ssize_t n = p->n, i;
    double sign[n], room[n];
    double share = self->rest_stop_share;
    int r, most = self->plan_max_steps;
    if (share <= 0.0) {
        return 0;
    }
    r = rooms_to_turn(self, p, q1, v1, lim, sign, room);
    if (r <= 0) {
        return r;
    }
    for (i = 0; i < n; i++) {
        double ours, speed = fabs(v1[i]), acc = sign[i] * a1[i];
        if (sign[i] == 0.0) {
            continue;
        }
        if (halt) {
            ours = least_distance_to_turn(speed, acc, lim->jerk_t[i], most, lim->acc_t[i]);
        }
        else {
            ours = own_stop_distance(speed, acc, lim->acc_t[i],
                                     self->joint_final_share * lim->jerk_t[i], most);
        }
        if (!(ours <= share * room[i])) {
            return 0;
        }
    }
    return 1;
}

/* Ali._onset_brakes_first: no moving axis' own stop, (7)-(10) with joint_final_share of its
   jerk, eases its deceleration this step */
static int
onset_brakes_first(const AliCore *self, Py_ssize_t n, const double *v1, const double *a1,
                   const Lim *lim)
{
    Py_ssize_t i;
    if (!self->rest_onset_ramp) {
        return 0;
    }
    for (i = 0; i < n; i++) {
        double along, decel;
        if (v1[i] == 0.0) {
            continue;
        }
        along = v1[i] > 0.0 ? a1[i] : -a1[i];
        decel = reduced_acceleration_limit(fabs(v1[i]), along, lim->acc_t[i],
                                           self->joint_final_share * lim->jerk_t[i]);
        if (-decel > along) {
            return 0;
        }
    }
    return 1;
}

/* Ali._comes_to_rest: the desired trajectory, slowing along its line as at the newest sample,
   comes to rest within rest_margin times the samples a per-axis stop would pass (or the curve's
   slope there no longer points along the command's velocity); -1 on an error */
static int
comes_to_rest(AliCore *self, const PathView *p, const double *v1, const Lim *lim)
{
    Py_ssize_t n = p->n, i;
    double k = (double)p->newest, slope[n], bend[n];
    double dot = 0.0, along = 0.0, speed2 = 0.0, to_rest, steps = 0.0;
    if (path_slope(self, p, k, slope) < 0 || curve_bend(&self->cache, p, k, bend) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        dot += slope[i] * v1[i];
    }
    if (!(dot > 0.0)) {
        return 1; /* the curve has turned back by the newest sample */
    }
    for (i = 0; i < n; i++) {
        along += slope[i] * bend[i];
    }
    if (!(along < 0.0)) {
        return 0;
    }
    for (i = 0; i < n; i++) {
        speed2 += slope[i] * slope[i];
    }
    to_rest = py_div(speed2, -along);
    for (i = 0; i < n; i++) {
        double v = fabs(v1[i]), acc = lim->acc_t[i], jerk = lim->jerk_t[i];
        if (v * jerk >= acc * acc) {
            steps = py_max2(steps, py_div(v, acc) + py_div(acc, jerk));
        }
        else {
            steps = py_max2(steps, 2.0 * py_sqrt(py_div(v, jerk)));
        }
    }
    if (PyErr_Occurred()) {
        return -1;
    }
    return to_rest < self->rest_margin * 0.5 * steps;
}

/* Ali._joint_ramp_shift: the smallest shift of s from q_at that brakes no axis moving along the
   path harder than its reduced limit */
static double
joint_ramp_shift(const double *slope, const double *q_at, const double *q1, const double *v1,
                 const double *reduced, Py_ssize_t n)
{
    Py_ssize_t i;
    double lowest = -INFINITY;
    for (i = 0; i < n; i++) {
        double g = slope[i], v = v1[i], r, x, bound;
        if (g == 0.0 || v == 0.0 || (g > 0.0) != (v > 0.0)) {
            continue;
        }
        x = q_at[i] - q1[i];
        r = reduced[i];
        bound = g > 0.0 ? py_div((v - r) - x, g) : py_div((v + r) - x, g);
        lowest = py_max2(lowest, bound);
    }
    return lowest;
}

/* Ali._joint_floor: the smallest advance of s that brakes no axis harder than `reduced`,
   linearised at s1 + sigma_lin and then newton_steps times where it put s; 0 or -1 */
static int
joint_floor(AliCore *self, const PathView *p, double sigma_lin, const double *slope,
            const double *q_lin, double s1, double s_top, const double *q1, const double *v1,
            const double *reduced, int newton_steps, double *out)
{
    Py_ssize_t n = p->n;
    double floor = sigma_lin + joint_ramp_shift(slope, q_lin, q1, v1, reduced, n);
    int m;
    for (m = 0; m < newton_steps; m++) {
        double at = py_min2(py_max2(s1 + floor, s1), s_top), q_at[n], g_at[n];
        if (path_slope(self, p, at, g_at) < 0 || point(self, p, at, q_at) < 0) {
            return -1;
        }
        floor = (at - s1) + joint_ramp_shift(g_at, q_at, q1, v1, reduced, n);
    }
    *out = floor;
    return 0;
}

/* Ali._line_jerk_share: share of the jerk limits the exact line stop plans with */
static double
line_jerk_share(const AliCore *self)
{
    return self->rest_start ? self->rest_line_share : self->line_share;
}

/* Ali._line_stop_fits: each axis' own final stop (eqs. (7)-(10), line_share of its jerk limit)
   ends before a received sample m, the curve is straight to sample m + line_samples_after and
   the command's velocity and acceleration point along it: 1, else 0; -1 with an exception set */
static int
line_stop_fits(AliCore *self, const PathView *p, double s1, const double *q1, const double *v1,
               const double *a1, const Lim *lim)
{
    Py_ssize_t n = p->n, i;
    long long k = p->newest, m, last, first, end = self->line_end;
    long long after = self->line_samples_after;
    double travel[n], sample[n], unit[n], room[n], norm = 0.0, ratio = -INFINITY, kd, kd1;
    double share = line_jerk_share(self);
    int r, pass, positive;
    self->line_end = -1; /* set again to m below if the line stop runs */
    /* on the profile of (7)-(10): no axis' deceleration more than its jerk over (9), where (10)
       would hold it back */
    for (i = 0; i < n; i++) {
        ratio = py_max2(ratio, py_div(fabs(v1[i]), share * lim->jerk_t[i]));
    }
    if (PyErr_Occurred() || steps_for_ratio(ratio, &positive, &kd, &kd1) < 0) { /* (7), (8) */
        return -1;
    }
    if (positive) {
        for (i = 0; i < n; i++) {
            double jerk = share * lim->jerk_t[i];
            double limit = fabs(v1[i]) / kd1 + kd / 2.0 * jerk; /* (9) */
            if (0.0 < limit && limit <= lim->acc_t[i] && fabs(a1[i]) - jerk > limit + 1e-6 * jerk) {
                return 0;
            }
        }
    }
    if (py_floor(s1, &first) < 0) {
        return -1;
    }
    first += 1;
    if (first + after > k) {
        return 0;
    }
    if (end >= first) {
        /* the line stop ran last step and ends before that sample: it only comes closer */
        m = end;
        goto stays_straight;
    }
    /* the farthest a sample that may end the stop lies along each axis' velocity: a simulation
       beyond it cannot fit (given up a relative 1e-12 past it, against rounding) */
    for (i = 0; i < n; i++) {
        room[i] = -INFINITY;
    }
    for (m = first; m < k + 1 - after; m++) {
        if (read_sample(p, m, sample) < 0) {
            return -1;
        }
        for (i = 0; i < n; i++) {
            room[i] = py_max2(room[i], (v1[i] > 0.0 ? 1.0 : -1.0) * (sample[i] - q1[i]));
        }
    }
    for (i = 0; i < n; i++) {
        double v = v1[i], sign, jerk, speed, acc, distance = 0.0, most = room[i] * (1.0 + 1e-12);
        int step, rested = 0;
        travel[i] = 0.0;
        if (v == 0.0) {
            continue;
        }
        sign = v > 0.0 ? 1.0 : -1.0;
        jerk = share * lim->jerk_t[i];
        speed = fabs(v);
        acc = sign * a1[i];
        for (step = 0; step < self->plan_max_steps; step++) {
            /* (7)-(10), then (13), (14) */
            double decel = reduced_acceleration_limit(speed, acc, lim->acc_t[i], jerk);
            double speed_next = py_max2(speed + py_max2(-decel, acc - jerk), 0.0);
            acc = speed_next - speed;
            speed = speed_next;
            distance += speed;
            if (speed == 0.0) {
                rested = 1;
                break;
            }
            if (distance * (1.0 + 1e-9) > most) {
                return PyErr_Occurred() ? -1 : 0;
            }
        }
        if (PyErr_Occurred()) {
            return -1;
        }
        if (!rested) {
            return 0;
        }
        travel[i] = sign * distance * (1.0 + 1e-9);
    }
    /* the first received sample beyond every axis' rest (with line_samples_after more): the
       curve up to it is final, so once the line stop runs, it runs to the end */
    for (m = first;; m++) {
        if (m + after > k) {
            return 0;
        }
        if (read_sample(p, m, sample) < 0) {
            return -1;
        }
        pass = 1;
        for (i = 0; i < n; i++) {
            double d = travel[i];
            if (d != 0.0 && !((sample[i] - q1[i]) * d >= d * d)) {
                pass = 0;
                break;
            }
        }
        if (pass) {
            break;
        }
    }
stays_straight: /* Ali._line_stays_straight */
    last = m + after;
    r = straight(self, p, s1, last);
    if (r <= 0) {
        return r;
    }
    if (read_sample(p, last, sample) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        sample[i] = sample[i] - q1[i];
        norm += sample[i] * sample[i];
    }
    norm = py_sqrt(norm);
    if (norm == 0.0) {
        return PyErr_Occurred() ? -1 : 0;
    }
    for (i = 0; i < n; i++) {
        unit[i] = py_div(sample[i], norm);
    }
    for (r = 0; r < 2; r++) {
        double along, across = along_across(r == 0 ? v1 : a1, unit, n, &along);
        if (across > self->line_alignment * fabs(along) + 1e-15) {
            return PyErr_Occurred() ? -1 : 0;
        }
    }
    if (PyErr_Occurred()) {
        return -1;
    }
    self->line_end = m;
    return 1;
}

/* Ali.step after the arguments are read: choose s(k) by steps 2-5 of ali.py's docstring */
/* -- stage 3b: braking that can be held or eased off (recoverable.py) ---------------------- */

#define BEYOND_GROWTH 1.5 /* _BEYOND_GROWTH: spacing of the points beyond the newest sample */
#define BEYOND_REACH 1e7  /* _BEYOND_REACH: the farthest of them [samples] */
#define BISECTIONS 12     /* _BISECTIONS */
#define EASE_STEPS 100000 /* _EASE_STEPS: most steps the ease-off is followed */
#define RECOVER_ROUNDING 1e-9 /* _ROUNDING: relative slack on the limits */
#define WHOLE_ROWS 64 /* segments beyond the newest sample whose bounds one call keeps */

/* what recoverable_braking's closures share */
typedef struct {
    BoundsCache *bounds;
    Py_ssize_t n;
    long long newest, first;
    double s1, sigma1;
    const double *jerk;               /* the jerk limits with the margin taken off */
    const double *acc_top, *jerk_top; /* ... with the rounding slack on */
    const double *slope, *bend;       /* c', c'' at the newest sample (c'' clamped) */
    const double *shared_acc, *shared_jerk;
    int n_far;                        /* the points beyond the newest sample: */
    const double *far_m, *far_rows;   /* where, and the bounds there (6 n doubles each) */
    double *whole_rows;               /* beyond(d) of the segments d = 1 .. WHOLE_ROWS ... */
    unsigned char *whole_made;        /* ... once made (they do not change within a call) */
} Recovery;

/* beyond(d): the bounds d samples beyond the newest one, into row (6 n doubles) */
static void
recovery_beyond(const Recovery *r, double d, double *row)
{
    Py_ssize_t i, n = r->n;
    for (i = 0; i < n; i++) {
        double v = r->slope[i], a = r->bend[i], j = r->shared_jerk[i], aa = r->shared_acc[i];
        double grown = ((0.5 * j) * d) * d;
        row[i] = v + py_max2((a * d) - grown, (-aa) * d);
        row[n + i] = v + py_min2((a * d) + grown, aa * d);
        row[2 * n + i] = py_max2(-aa, a - (j * d));
        row[3 * n + i] = py_min2(aa, a + (j * d));
        row[4 * n + i] = -r->shared_jerk[i];
        row[5 * n + i] = r->shared_jerk[i];
    }
}

/* _rests: the speed sigma covers letting go of b at the jerk limits on slopes steepest
   (min(..., default=inf) over the axes with a slope) */
static int
rests(double sigma, double b, const double *steepest, const double *jerk, Py_ssize_t n)
{
    Py_ssize_t i;
    double rate = INFINITY, need;
    int any = 0;
    for (i = 0; i < n; i++) {
        if (steepest[i] > 0.0) {
            double x = jerk[i] / steepest[i];
            rate = any ? py_min2(rate, x) : x;
            any = 1;
        }
    }
    need = py_div(b * b, 2.0 * rate);
    if (PyErr_Occurred()) {
        return -1;
    }
    return sigma >= need;
}

/* _worst_acceleration: max(abs(hi2 x - lo1 b), abs(lo2 x - hi1 b)), of holds and eases_off */
static inline double
worst_acceleration(const double *row, Py_ssize_t n, Py_ssize_t i, double x, double b)
{
    double up = fabs((row[3 * n + i] * x) - (row[i] * b));
    double down = fabs((row[2 * n + i] * x) - (row[n + i] * b));
    return py_max2(up, down);
}

/* holds(b): b held, then let go at rest, keeps every axis within its limits (1), or not (0) */
static int
recovery_holds(const Recovery *r, double b)
{
    Py_ssize_t i, n = r->n;
    double sigma = r->sigma1 - b;
    double s = r->s1 + sigma;
    double s2 = sigma * sigma;
    double steepest[n];
    long long idx, count;
    int received;
    for (i = 0; i < n; i++) {
        steepest[i] = 0.0;
    }
    for (received = 1; received >= 0; received--) {
        count = received ? r->newest - r->first : (long long)r->n_far;
        for (idx = 0; idx < count; idx++) {
            const double *row;
            double m, x, rest, rt;
            if (received) {
                row = bounds_row(r->bounds, r->first + idx);
                m = (double)(r->first + idx);
            }
            else {
                row = r->far_rows + idx * 6 * n;
                m = r->far_m[idx];
            }
            x = m - s;
            if (x < -1.0) {
                continue; /* behind the segment the command is on */
            }
            rest = s2 - ((2.0 * b) * x); /* sigma^2 where the segment starts */
            if (rest <= 0.0) {
                return rests(sigma, b, steepest, r->jerk, n);
            }
            rt = py_sqrt(rest);
            for (i = 0; i < n; i++) {
                const double *lo2 = row + 2 * n, *hi2 = row + 3 * n;
                const double *lo3 = row + 4 * n, *hi3 = row + 5 * n;
                double q2, q3, up, down;
                steepest[i] = py_max3(steepest[i], -row[i], row[n + i]);
                q2 = worst_acceleration(row, n, i, rest, b);
                up = fabs(((hi3[i] * rest) * rt) - (((3.0 * lo2[i]) * rt) * b));
                down = fabs(((lo3[i] * rest) * rt) - (((3.0 * hi2[i]) * rt) * b));
                q3 = py_max2(up, down);
                if (q2 > r->acc_top[i] || q3 > r->jerk_top[i]) {
                    return 0;
                }
            }
        }
    }
    return rests(sigma, b, steepest, r->jerk, n);
}

/* segment(m): the bounds over segment m, received or beyond the newest sample (into far) */
static const double *
recovery_segment(const Recovery *r, long long m, double *far)
{
    long long whole = m - r->newest;
    if (m < r->newest) {
        return bounds_row(r->bounds, m > r->first ? m : r->first);
    }
    if (whole < WHOLE_ROWS) {
        double *row = r->whole_rows + whole * 6 * r->n;
        if (!r->whole_made[whole]) {
            recovery_beyond(r, (double)whole + 1.0, row);
            r->whole_made[whole] = 1;
        }
        return row;
    }
    recovery_beyond(r, (double)whole + 1.0, far);
    return far;
}

/* eases_off(b): b taken back as fast as the jerk limits allow keeps every axis within them */
static int
recovery_eases_off(const Recovery *r, double b)
{
    Py_ssize_t i, n = r->n;
    double sigma = r->sigma1 - b;
    double s = r->s1 + sigma;
    long step;
    for (step = 0; step < EASE_STEPS; step++) {
        double far[6 * n], rate = INFINITY, least = 0.0, s2;
        const double *row;
        long long m;
        if (b <= 0.0) {
            return 1; /* coasting from here keeps the limits */
        }
        if (py_floor(s, &m) < 0) {
            return -1;
        }
        row = recovery_segment(r, m, far);
        s2 = sigma * sigma;
        for (i = 0; i < n; i++) {
            const double *lo1 = row, *hi1 = row + n, *lo2 = row + 2 * n, *hi2 = row + 3 * n;
            const double *lo3 = row + 4 * n, *hi3 = row + 5 * n;
            double j_lim = r->jerk[i];
            double q2 = worst_acceleration(row, n, i, s2, b);
            double top = ((hi3[i] * s2) * sigma) - (((3.0 * lo2[i]) * sigma) * b); /* + c' r */
            double bottom = ((lo3[i] * s2) * sigma) - (((3.0 * hi2[i]) * sigma) * b);
            if (q2 > r->acc_top[i]) {
                return 0;
            }
            /* c' r lies in [lo1 r, hi1 r] (r >= 0): each sign of the slope bounds r */
            if (hi1[i] > 0.0) {
                rate = py_min2(rate, (j_lim - top) / hi1[i]);
            }
            else if (hi1[i] < 0.0) {
                least = py_max2(least, (j_lim - top) / hi1[i]);
            }
            else if (top > j_lim) {
                return 0;
            }
            if (lo1[i] < 0.0) {
                rate = py_min2(rate, (j_lim + bottom) / -lo1[i]);
            }
            else if (lo1[i] > 0.0) {
                least = py_max2(least, (-j_lim - bottom) / lo1[i]);
            }
            else if (bottom < -j_lim) {
                return 0;
            }
        }
        rate = py_min2(rate, b);
        if (rate < least) {
            return 0; /* no release within the jerk limits of every axis */
        }
        b -= rate;
        sigma -= b;
        if (sigma <= 0.0) {
            return 0; /* at rest with the braking still on */
        }
        s += sigma;
    }
    return 0;
}

static int
recovery_recoverable(const Recovery *r, double b)
{
    int held = recovery_holds(r, b);
    return held != 0 ? held : recovery_eases_off(r, b);
}

#define MOST_SHARE 0.999 /* recoverable._MOST_SHARE */

/* recoverable_braking: the hardest deceleration <= braking whose state is recoverable, with
   program_share and viable_margin as the margin, into *out */
static int
recoverable_braking(AliCore *self, const PathView *p, double s1, double sigma1, double braking,
                    const Lim *lim, double *out)
{
    Py_ssize_t i, n = p->n;
    long long newest = p->newest, offset = p->offset, first;
    double keep = 1.0 - self->viable_margin;
    double share = self->has_program_share ? py_max2(self->program_share, p->share) : p->share;
    double jerk_share =
        self->has_program_share ? py_max2(self->program_share, p->jerk_share) : p->jerk_share;
    share = py_min2(share, MOST_SHARE);
    jerk_share = py_min2(jerk_share, MOST_SHARE);
    double acc[n], jerk[n], q0[n], q1[n], q2[n], slope[n], bend[n], shared_acc[n];
    double shared_jerk[n], acc_top[n], jerk_top[n], d, lo, hi;
    int n_far = 0, f, r;
    Recovery rec;
    for (i = 0; i < n; i++) {
        acc[i] = lim->acc_t[i] * keep;
        jerk[i] = lim->jerk_t[i] * keep;
    }
    if (newest - 4 < offset) {
        *out = braking; /* too few samples to bound the path beyond them */
        return 0;
    }
    if (py_floor(s1, &first) < 0) {
        return -1;
    }
    if (offset + 3 > first) {
        first = offset + 3; /* the segment the command is on */
    }
    if (bounds_fill(&self->bounds, &self->cache, p, first, newest) < 0 ||
        read_sample(p, newest - 2, q0) < 0 || read_sample(p, newest - 1, q1) < 0 ||
        read_sample(p, newest, q2) < 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        shared_acc[i] = share * acc[i];
        shared_jerk[i] = jerk_share * jerk[i];
        slope[i] = q2[i] - q1[i];
        bend[i] = py_min2(py_max2((q2[i] - (2.0 * q1[i])) + q0[i], -shared_acc[i]),
                          shared_acc[i]);
    }
    for (d = 1.0; d < BEYOND_REACH; d *= BEYOND_GROWTH) {
        n_far++;
    }
    {
        double far_m[n_far], far_rows[n_far * 6 * n], whole_rows[WHOLE_ROWS * 6 * n];
        unsigned char whole_made[WHOLE_ROWS] = {0};
        rec.bounds = &self->bounds;
        rec.n = n;
        rec.newest = newest;
        rec.first = first;
        rec.s1 = s1;
        rec.sigma1 = sigma1;
        rec.jerk = jerk;
        rec.acc_top = acc_top;
        rec.jerk_top = jerk_top;
        rec.slope = slope;
        rec.bend = bend;
        rec.shared_acc = shared_acc;
        rec.shared_jerk = shared_jerk;
        rec.n_far = n_far;
        rec.far_m = far_m;
        rec.far_rows = far_rows;
        rec.whole_rows = whole_rows;
        rec.whole_made = whole_made;
        for (d = 1.0, f = 0; d < BEYOND_REACH; d *= BEYOND_GROWTH, f++) {
            far_m[f] = (double)newest + d;
            recovery_beyond(&rec, d, far_rows + f * 6 * n);
        }
        for (i = 0; i < n; i++) {
            acc_top[i] = acc[i] * (1.0 + RECOVER_ROUNDING);
            jerk_top[i] = jerk[i] * (1.0 + RECOVER_ROUNDING);
        }
        r = recovery_recoverable(&rec, braking);
        if (r < 0) {
            return -1;
        }
        if (r) {
            *out = braking;
            return 0;
        }
        lo = 0.0; /* coasting is recoverable */
        hi = braking;
        for (f = 0; f < BISECTIONS; f++) {
            double mid = 0.5 * (lo + hi);
            r = recovery_recoverable(&rec, mid);
            if (r < 0) {
                return -1;
            }
            if (r) {
                lo = mid;
            }
            else {
                hi = mid;
            }
        }
        *out = lo;
        return 0;
    }
}

static PyObject *
step_impl(AliCore *self, const PathView *p, const double *q1, const double *v1, const double *a1,
          double s_prev, const Lim *lim)
{
    Py_ssize_t n = p->n;
    long long k = p->newest;
    double s1, s2, s3, sigma1, alpha1, s_top;
    double q[n], s;
    double nat, s_lin, sigma_lin, q_lin[n], slope[n];
    double acc_s, jerk_down, jerk_up, jerk_final, sigma_acc, sigma_jerk, sigma;
    Range shift;
    Py_ssize_t active_axis;
    int active_jerk, feasible, on_path, plan_valid;
    int straight_ahead = 0; /* the received path from s1 on is one line (tested when needed) */
    int tested = 0;         /* ... and tested this step */
    int onset = 0; /* the joint-space ramp runs this step only: its braking still builds up */
    int ramp;
    int line = 0;           /* the exact line stop of stage 5 runs this step */
    long iterations;

    if (self->axis_stop) {
        return axis_step(q1, v1, a1, s_prev, lim, n);
    }
    if (!self->has_hist) {
        /* the command followed the desired samples until now: s(k-m) = k-m */
        self->has_hist = 1;
        self->s_hist[0] = s_prev;
        self->s_hist[1] = s_prev - 1.0;
        self->s_hist[2] = s_prev - 2.0;
    }
    s1 = self->s_hist[0];
    s2 = self->s_hist[1];
    s3 = self->s_hist[2];
    sigma1 = s1 - s2;
    alpha1 = sigma1 - (s2 - s3);
    s_top = (double)k;
    self->steps += 1;
    if (self->steps == 1 && self->straight_tolerance >= 0.0) {
        int r = straight(self, p, s1, p->newest);
        if (r < 0) {
            return NULL;
        }
        straight_ahead = r;
        tested = 1;
        self->straight_start = r;
        self->rest_start = 0;
        if (r) {
            int rest = comes_to_rest(self, p, v1, lim);
            if (rest < 0) {
                return NULL;
            }
            self->rest_start = rest;
            if (rest) {
                rest = !stop_ends_before_rest(self, p, q1, v1, a1, lim, 0);
                if (PyErr_Occurred()) {
                    return NULL;
                }
            }
            r = !rest;
        }
        self->joint_ramp = r;
        if (straight_ahead && !r && onset_brakes_first(self, n, v1, a1, lim)) {
            onset = stop_ends_before_rest(self, p, q1, v1, a1, lim, 1);
            if (onset < 0) {
                return NULL;
            }
        }
    }
    else if (self->straight_start && !self->joint_ramp && self->rest_stop_recheck) {
        int r = stop_ends_before_rest(self, p, q1, v1, a1, lim, 0), halts = 0;
        if (r < 0) {
            return NULL;
        }
        if (!r && onset_brakes_first(self, n, v1, a1, lim)) {
            halts = stop_ends_before_rest(self, p, q1, v1, a1, lim, 1);
            if (halts < 0) {
                return NULL;
            }
        }
        if (r || halts) {
            straight_ahead = straight(self, p, s1, p->newest);
            if (straight_ahead < 0) {
                return NULL;
            }
            tested = 1;
            /* r: the desired can no longer turn back before each axis' own stop ends */
            self->joint_ramp = r && straight_ahead;
            onset = halts && straight_ahead;
        }
    }
    ramp = self->joint_ramp || onset; /* the joint-space ramp runs this step */
    if (!self->has_revision) {
        self->has_revision = 1;
        self->revision = p->revision;
    }
    else if (p->revision != self->revision) {
        if (start_join(self, p, s1, lim) < 0) {
            return NULL;
        }
    }
    plan_valid = self->plan_revision == p->revision && has_plan(self);
    if (plan_valid && self->steps % self->replan_every) {
        /* between attempts to improve it, follow the checked plan */
        if (follow(self, p, s1, q1, &s, q) < 0) {
            return NULL;
        }
        self->s_hist[2] = s2;
        self->s_hist[1] = s1;
        self->s_hist[0] = s;
        return make_outcome(q, n, s, NULL, 1, 1, on_path_at(self, s));
    }

    /* stage 2: capacities of this step, from the curve linearised at the zero-jerk continuation */
    nat = sigma1 + alpha1;
    s_lin = py_min2(py_max2(s1 + nat, s1), s_top);
    sigma_lin = s_lin - s1;
    if (point(self, p, s_lin, q_lin) < 0 || path_slope(self, p, s_lin, slope) < 0) {
        return NULL;
    }
    shift = shift_range(slope, q_lin, q1, v1, a1, lim, n);
    if (isfinite(shift.acc_lo)) {
        acc_s = py_max2(sigma1 - (sigma_lin + shift.acc_lo), 0.0); /* deceleration, (13) in s */
    }
    else {
        acc_s = 1.0;
    }
    if (isfinite(shift.jerk_lo)) {
        jerk_down = py_max2(nat - (sigma_lin + shift.jerk_lo), 0.0); /* (14) in s */
        jerk_up = py_max2((sigma_lin + shift.jerk_hi) - nat, 0.0);
    }
    else {
        jerk_down = jerk_up = 1.0;
    }

    /* stage 4: the final approach of Section II-B on the scalar s */
    /* (on a path straight at the trigger, with no reserve for the unreceived path: its timing
       cannot matter to the joint-space ramp below) */
    if (ramp && !tested) {
        straight_ahead = straight(self, p, s1, p->newest); /* still straight ahead? */
        if (straight_ahead < 0) {
            return NULL;
        }
    }
    if (final_jerk(self, p, jerk_up, sigma1, acc_s, s1, s_top,
                   ramp ? 0.0 : self->beyond_reserve, ramp && straight_ahead, lim,
                   &jerk_final) < 0) {
        return NULL;
    }
    sigma_acc = sigma1 - acc_s;
    if (lim->final_stop && acc_s > 0.0) {
        /* no upward capacity: plan with almost none, i.e. brake no harder than now */
        double s_ramp;
        jerk_final = py_max2(jerk_final, 1e-12 * acc_s);
        s_ramp = sigma1 - reduced_acceleration_limit(sigma1, alpha1, acc_s, jerk_final);
        if ((ramp || (self->line_stop_at_rest && self->straight_start)) &&
            self->line_share > 0.0) {
            line = line_stop_fits(self, p, s1, q1, v1, a1, lim);
            if (line < 0) {
                return NULL;
            }
        }
        if (line) {
            /* stage 5: the exact line stop: each axis' own final stop, (7)-(10) with kappa of (8) */
            double reduced[n], jerk[n], zeros[n], share = line_jerk_share(self);
            Py_ssize_t i;
            for (i = 0; i < n; i++) {
                jerk[i] = share * lim->jerk_t[i];
                zeros[i] = 0.0;
            }
            /* (7)-(9) with share of the jerk, (10) with the whole jerk: an axis a rounding
               ahead of its profile eases back onto it at once (Python: _eased_limits) */
            if (reduced_acceleration_limits(v1, zeros, lim->acc_t, jerk, n, reduced) < 0) {
                return NULL;
            }
            for (i = 0; i < n; i++) {
                reduced[i] = eased(reduced[i], a1[i], lim->acc_t[i], lim->jerk_t[i]);
            }
            if (joint_floor(self, p, sigma_lin, slope, q_lin, s1, s_top, q1, v1, reduced,
                            self->line_newton_steps, &sigma_acc) < 0) {
                return NULL;
            }
        }
        else if (ramp) {
            /* and no axis braking harder than its own final stop, (7)-(10) in joint space */
            double reduced[n], joint, share;
            Py_ssize_t i;
            if (!straight_ahead) {
                self->bent_ahead = 1; /* a bend ahead: joint_final_share from now on */
            }
            /* on a line so far: all but rounding */
            share = self->bent_ahead || self->rest_start ? self->joint_final_share
                                                         : self->joint_straight_share;
            for (i = 0; i < n; i++) {
                /* (with the whole jerk in (10): Python's _eased_limits) */
                reduced[i] = eased_acceleration_limit(v1[i], a1[i], lim->acc_t[i],
                                                      share * lim->jerk_t[i], lim->jerk_t[i]);
            }
            if (joint_floor(self, p, sigma_lin, slope, q_lin, s1, s_top, q1, v1, reduced,
                            self->rest_start ? self->rest_newton_steps
                                             : self->joint_newton_steps,
                            &joint) < 0) {
                return NULL;
            }
            sigma_acc = py_max2(joint, s_ramp);
        }
        else {
            sigma_acc = s_ramp;
        }
    }
    sigma_jerk = nat - jerk_down;
    if (sigma_jerk >= sigma_acc) {
        sigma = sigma_jerk;
        active_axis = shift.jerk_axis;
        active_jerk = 1;
    }
    else {
        sigma = sigma_acc;
        active_axis = shift.acc_axis;
        active_jerk = 0;
    }
    sigma = py_min2(py_max2(sigma, sigma_lin + range_lo(&shift)), sigma_lin + range_hi(&shift));
    if (self->recoverable && lim->final_stop && sigma < sigma1 && !(line || ramp)) {
        /* stage 3b: brake no harder than a state that can be held or eased off, on every
           continuation that uses no more of the limits than the program (stated or seen) */
        double braking;
        if (PyErr_Occurred() ||
            recoverable_braking(self, p, s1, sigma1, sigma1 - sigma, lim, &braking) < 0) {
            return NULL;
        }
        sigma = sigma1 - braking;
    }
    if (line || ramp) {
        /* the line stop and the joint-space ramp run at the jerk limit: the range linearised
           at s_lin would cut them short, so linearise it again where s is */
        int m, newton_steps = line ? self->line_newton_steps : self->joint_range_newton_steps;
        for (m = 0; m < newton_steps; m++) {
            double at = py_min2(py_max2(s1 + sigma, s1), s_top), q_at[n], g_at[n];
            Range shift_at;
            if (path_slope(self, p, at, g_at) < 0 || point(self, p, at, q_at) < 0) {
                return NULL;
            }
            shift_at = shift_range(g_at, q_at, q1, v1, a1, lim, n);
            sigma = py_min2(py_max2(sigma_acc, (at - s1) + range_lo(&shift_at)),
                            (at - s1) + range_hi(&shift_at));
        }
    }
    /* s never decreases and stays on known samples */
    sigma = py_min2(py_max2(sigma, 0.0), s_top - s1);
    if (PyErr_Occurred()) {
        return NULL;
    }

    /* stage 2: exact check, and the nearest feasible s if it fails */
    if (settle(self, p, s1 + sigma, s1, q1, v1, a1, lim, &s, q, &feasible, &iterations) < 0) {
        return NULL;
    }
    if (s != s1 && lim->final_stop) {
        int here = stops_here(self, p, s1, s2, q1, v1, a1, lim);
        if (here < 0) {
            return NULL;
        }
        if (here) {
            s = s1;
            memcpy(q, q1, sizeof(double) * (size_t)n);
            feasible = 1;
            drop_plan(self);
        }
    }

    /* stage 6: take a step only if a checked plan to standstill continues from it */
    plan_valid = self->plan_revision == p->revision && has_plan(self);
    if (line && feasible) {
        /* the line stop is checked each step and ends on received samples; a plan in s would
           brake it less hard than each axis may */
        drop_plan(self);
    }
    else if (plan_valid && !(feasible && s < self->plan[self->plan_start])) {
        if (follow(self, p, s1, q1, &s, q) < 0) {
            return NULL;
        }
        feasible = 1;
    }
    else if (feasible && lim->final_stop && jerk_final > 0.0 && acc_s > 0.0) {
        int f, found = 0;
        f = plan_valid ? (self->plan_factors_skipped < self->n_factors ? self->plan_factors_skipped
                                                                        : self->n_factors)
                       : 0;
        for (; f < self->n_factors; f++) { /* the most aggressive first */
            iterations += 1;
            found = braking_plan(self, p, s, q, s1, s2, q1, v1, acc_s,
                                 self->plan_jerk_factors[f] * jerk_final, lim);
            if (found < 0) {
                return NULL;
            }
            if (found || self->plan_left_path) {
                break; /* a gentler plan would need even more of the path */
            }
        }
        if (found) {
            adopt_plan(self);
            self->plan_revision = p->revision;
        }
        else if (plan_valid) { /* no checked continuation from the candidate: keep the plan */
            if (follow(self, p, s1, q1, &s, q) < 0) {
                return NULL;
            }
        }
    }
    /* a line stop's next step is the line stop again, on received samples */
    if (feasible && lim->final_stop && !line && !has_plan(self) && s != s1 && !self->has_join) {
        int r = viable(self, p, s, q, s1, q1, v1, lim);
        if (r < 0) {
            return NULL;
        }
        /* stage 7: no next step from it, on the path continued by its extrapolation: brake less */
        if (!r && rescue(self, p, &s, q, s1, q1, v1, a1, lim) < 0) {
            return NULL;
        }
    }
    if (!feasible && lim->final_stop) {
        /* can_keep_limits(a1, limits.acc_target, limits.jerk_target) */
        Py_ssize_t i;
        int within = 1;
        for (i = 0; i < n; i++) {
            if (!(fabs(a1[i]) <= lim->acc_t[i] + lim->jerk_t[i])) {
                within = 0;
                break;
            }
        }
        if (within) {
            /* stage 8: no point of the path is within the limits: leave it rather than exceed one */
            self->axis_stop = 1;
            drop_plan(self);
            return axis_step(q1, v1, a1, s1, lim, n);
        }
    }
    if (PyErr_Occurred()) {
        return NULL;
    }
    self->s_hist[2] = s2;
    self->s_hist[1] = s1;
    self->s_hist[0] = s;
    on_path = on_path_at(self, s);
    if (s == s1 && sigma1 == 0.0) {
        return make_outcome(q, n, s, NULL, iterations, feasible, on_path);
    }
    {
        PyObject *active = active_constraint(self, active_axis, active_jerk);
        if (active == NULL) {
            return NULL;
        }
        return make_outcome(q, n, s, active, iterations, feasible, on_path);
    }
}

static PyObject *
read_limit_list(PyObject *limits, PyObject *name, Py_ssize_t n, double *out)
{
    PyObject *x = PyObject_GetAttr(limits, name);
    if (x == NULL) {
        return NULL;
    }
    if (read_vector(x, n, out, "a limit list") < 0) {
        Py_DECREF(x);
        return NULL;
    }
    return x;
}

static const char *step_names[] = {"path", "q1", "v1", "a1", "s_prev", "limits"};
static const char *history_names[] = {"path", "q1", "q2", "q3", "s_prev", "limits"};

/* AliCore.step(path, q1, v1, a1, s_prev, limits) -> StepOutcome, or with history:
   AliCore.step_from_history(path, q1, q2, q3, s_prev, limits), v1 = q1 - q2 and
   a1 = v1 - (q2 - q3) as pathstop.stopper computes them */
static PyObject *
step_call(AliCore *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames,
          int history)
{
    const char **names = history ? history_names : step_names;
    const char *fn = history ? "step_from_history" : "step";
    PyObject *argv[6] = {NULL, NULL, NULL, NULL, NULL, NULL};
    PyObject *result = NULL, *x;
    PathView p;
    Py_ssize_t i, n, nkw = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
    double s_prev;
    int final_stop;

    if (nargs > 6) {
        PyErr_Format(PyExc_TypeError, "%s() takes 6 arguments (%zd given)", fn, nargs);
        return NULL;
    }
    for (i = 0; i < nargs; i++) {
        argv[i] = args[i];
    }
    for (i = 0; i < nkw; i++) {
        PyObject *key = PyTuple_GET_ITEM(kwnames, i);
        int j, found = 0;
        for (j = 0; j < 6; j++) {
            if (PyUnicode_CompareWithASCIIString(key, names[j]) == 0) {
                if (argv[j] != NULL) {
                    PyErr_Format(PyExc_TypeError, "%s() got multiple values for '%s'", fn,
                                 names[j]);
                    return NULL;
                }
                argv[j] = args[nargs + i];
                found = 1;
            }
        }
        if (!found) {
            PyErr_Format(PyExc_TypeError, "%s() got an unexpected keyword argument '%U'", fn,
                         key);
            return NULL;
        }
    }
    for (i = 0; i < 6; i++) {
        if (argv[i] == NULL) {
            PyErr_Format(PyExc_TypeError, "%s() missing argument '%s'", fn, names[i]);
            return NULL;
        }
    }
    if (ensure_capacity(self) < 0 || read_path(argv[0], &p) < 0) {
        return NULL;
    }
    n = p.n;
    {
        double q1[n], v1[n], a1[n], acc_t[n], jerk_t[n], acc_c[n], jerk_c[n];
        PyObject *held[4] = {NULL, NULL, NULL, NULL};
        Lim lim;
        if (read_vector(argv[1], n, q1, "q1") < 0 ||
            read_vector(argv[2], n, v1, history ? "q2" : "v1") < 0 ||
            read_vector(argv[3], n, a1, history ? "q3" : "a1") < 0) {
            goto done;
        }
        if (history) { /* v1 = q1 - q2, a1 = v1 - (q2 - q3), in place */
            for (i = 0; i < n; i++) {
                double q2 = v1[i], q3 = a1[i];
                v1[i] = q1[i] - q2;
                a1[i] = v1[i] - (q2 - q3);
            }
        }
        s_prev = PyFloat_AsDouble(argv[4]);
        if (s_prev == -1.0 && PyErr_Occurred()) {
            goto done;
        }
        held[0] = read_limit_list(argv[5], str_acc_target, n, acc_t);
        held[1] = held[0] ? read_limit_list(argv[5], str_jerk_target, n, jerk_t) : NULL;
        held[2] = held[1] ? read_limit_list(argv[5], str_acc_check, n, acc_c) : NULL;
        held[3] = held[2] ? read_limit_list(argv[5], str_jerk_check, n, jerk_c) : NULL;
        for (i = 0; i < 4; i++) {
            Py_XDECREF(held[i]);
        }
        if (held[3] == NULL) {
            goto done;
        }
        x = PyObject_GetAttr(argv[5], str_final_stop);
        if (x == NULL) {
            goto done;
        }
        final_stop = PyObject_IsTrue(x);
        Py_DECREF(x);
        if (final_stop < 0) {
            goto done;
        }
        lim.acc_t = acc_t;
        lim.jerk_t = jerk_t;
        lim.acc_c = acc_c;
        lim.jerk_c = jerk_c;
        lim.final_stop = final_stop;
        result = step_impl(self, &p, q1, v1, a1, s_prev, &lim);
        if (result == NULL && !PyErr_Occurred()) {
            PyErr_SetString(PyExc_SystemError, "pathstop._ali_c: step failed without an error");
        }
    }
done:
    Py_DECREF(p.samples);
    return result;
}

static PyObject *
AliCore_step(AliCore *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames)
{
    return step_call(self, args, nargs, kwnames, 0);
}

static PyObject *
AliCore_step_from_history(AliCore *self, PyObject *const *args, Py_ssize_t nargs,
                          PyObject *kwnames)
{
    return step_call(self, args, nargs, kwnames, 1);
}

/* AliCore.reset(): forget the path parameter history, the look-ahead plan and cached segments */
static PyObject *
AliCore_reset(AliCore *self, PyObject *Py_UNUSED(ignored))
{
    cache_clear(&self->cache);
    bounds_clear(&self->bounds);
    self->has_hist = 0;
    self->n_capacities = 0;
    drop_plan(self);
    self->plan_revision = -1;
    self->steps = 0;
    self->has_revision = 0;
    self->has_join = 0;
    self->has_old = 0;
    Py_CLEAR(self->old_samples);
    self->join_off_path = 0;
    self->axis_stop = 0;
    self->joint_ramp = 0;
    self->straight_start = 0;
    self->rest_start = 0;
    self->bent_ahead = 0;
    self->line_end = -1;
    Py_RETURN_NONE;
}

/* AliCore.start_from(s1, s2, s3): the stop starts from a command that moved along the path
   at its own speed; s of the last three commands, newest first */
static PyObject *
AliCore_start_from(AliCore *self, PyObject *const *args, Py_ssize_t nargs)
{
    double s[3];
    Py_ssize_t i;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "start_from() takes s1, s2, s3");
        return NULL;
    }
    for (i = 0; i < 3; i++) {
        s[i] = PyFloat_AsDouble(args[i]);
        if (s[i] == -1.0 && PyErr_Occurred()) {
            return NULL;
        }
    }
    self->has_hist = 1;
    self->s_hist[0] = s[0];
    self->s_hist[1] = s[1];
    self->s_hist[2] = s[2];
    Py_RETURN_NONE;
}

/* AliCore.before_revision(path): keep the path as it is before a revision, to blend from it
   onto the corrected one */
static PyObject *
AliCore_before_revision(AliCore *self, PyObject *path)
{
    PyObject *samples, *copy;
    long long offset, n;
    int error = 0;
    if (!self->has_hist) {
        Py_RETURN_NONE;
    }
    samples = PyObject_GetAttr(path, str_samples);
    if (samples == NULL) {
        return NULL;
    }
    copy = PySequence_List(samples); /* list(path.samples) */
    Py_DECREF(samples);
    if (copy == NULL) {
        return NULL;
    }
    offset = get_int_attr(path, str_offset, &error);
    n = error ? 0 : get_int_attr(path, str_n_axes, &error);
    if (error) {
        Py_DECREF(copy);
        return NULL;
    }
    Py_XSETREF(self->old_samples, copy);
    self->old_offset = offset;
    self->old_n = (Py_ssize_t)n;
    self->has_old = 1;
    cache_clear(&self->old_cache); /* a new SegmentCache */
    self->old_cache.revision = -1;
    Py_RETURN_NONE;
}

/* -- copies and pickles ---------------------------------------------------------------------- */

static int AliCore_init(AliCore *self, PyObject *args, PyObject *kwds);

static PyObject *
tuple_of(const double *x, Py_ssize_t n)
{
    Py_ssize_t i;
    PyObject *out = PyTuple_New(n);
    if (out == NULL) {
        return NULL;
    }
    for (i = 0; i < n; i++) {
        PyObject *v = PyFloat_FromDouble(x[i]);
        if (v == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        PyTuple_SET_ITEM(out, i, v);
    }
    return out;
}

/* __getstate__(): (instance __dict__ or None, the method's state). The segment caches are
   left out: a segment depends only on received samples, so it is recomputed identically. */
static PyObject *
AliCore_getstate(AliCore *self, PyObject *Py_UNUSED(ignored))
{
    PyObject *dict, *state;
    dict = PyObject_GetAttrString((PyObject *)self, "__dict__");
    if (dict == NULL) {
        if (!PyErr_ExceptionMatches(PyExc_AttributeError)) {
            return NULL;
        }
        PyErr_Clear();
        dict = Py_None;
        Py_INCREF(dict);
    }
    state = Py_BuildValue(
        "(i(diiiNiLdNddddididididiidiiddiidddiiiidNi)NNNLiLNNNiiiLiii)", 1, self->final_share,
        self->capacity_window, self->newton_steps, self->search_points,
        tuple_of(self->plan_jerk_factors, self->n_factors), self->plan_max_steps,
        self->replan_every, self->reach_margin, tuple_of(self->fractions, self->n_fractions),
        self->join_share, self->reach_floor, self->arrival_credit, self->beyond_reserve,
        self->rescue_points, self->straight_tolerance, self->joint_newton_steps,
        self->rest_margin, self->plan_factors_skipped, self->line_share,
        self->line_newton_steps, self->line_alignment, self->rescue_halvings, self->viable_depth,
        self->viable_margin, self->wide_search, self->viable_cubic_depth,
        self->straight_reach_floor, self->straight_arrival_credit, self->line_samples_after,
        self->line_stop_at_rest, self->rest_line_share, self->joint_final_share,
        self->rest_stop_share, self->rest_stop_recheck, self->rest_newton_steps,
        self->rest_onset_ramp, self->joint_range_newton_steps, self->joint_straight_share,
        self->has_program_share ? PyFloat_FromDouble(self->program_share) : Py_NewRef(Py_None),
        self->recoverable, self->has_hist ? tuple_of(self->s_hist, 3) : Py_NewRef(Py_None),
        tuple_of(self->capacities, self->capacities ? self->n_capacities : 0),
        self->plan ? tuple_of(self->plan + self->plan_start, self->plan_len - self->plan_start)
                   : PyTuple_New(0),
        self->plan_revision, self->plan_left_path, self->steps,
        self->has_revision ? PyLong_FromLongLong(self->revision) : Py_NewRef(Py_None),
        self->has_join ? Py_BuildValue("(dd)", self->join0, self->join1) : Py_NewRef(Py_None),
        self->has_old ? Py_BuildValue("(OLn)", self->old_samples, self->old_offset, self->old_n)
                      : Py_NewRef(Py_None),
        self->join_off_path, self->axis_stop, self->joint_ramp, self->line_end,
        self->straight_start, self->rest_start, self->bent_ahead);
    if (state == NULL) {
        Py_DECREF(dict);
        return NULL;
    }
    return Py_BuildValue("(NN)", dict, state);
}

static int
doubles_from(PyObject *seq, double *out, Py_ssize_t most, Py_ssize_t *count)
{
    Py_ssize_t n = PyObject_Length(seq);
    if (n < 0) {
        return -1;
    }
    if (n > most) {
        PyErr_SetString(PyExc_ValueError, "AliCore state: sequence too long");
        return -1;
    }
    *count = n;
    return n == 0 ? 0 : read_vector(seq, n, out, "AliCore state");
}

/* __setstate__(state): the inverse of __getstate__ */
static PyObject *
AliCore_setstate(AliCore *self, PyObject *arg)
{
    PyObject *dict, *state, *tunables, *hist, *caps, *plan, *revision, *join, *old;
    int version, plan_left_path, join_off_path, axis_stop, joint_ramp, straight_start;
    int rest_start, bent_ahead;
    long long plan_revision, steps, line_end;
    Py_ssize_t count;
    PyObject *init_args, *r;
    if (!PyArg_ParseTuple(arg, "OO!", &dict, &PyTuple_Type, &state) ||
        !PyArg_ParseTuple(state, "iO!OOOLpLOOOpppLppp", &version, &PyTuple_Type, &tunables, &hist,
                          &caps, &plan, &plan_revision, &plan_left_path, &steps, &revision,
                          &join, &old, &join_off_path, &axis_stop, &joint_ramp, &line_end,
                          &straight_start, &rest_start, &bent_ahead)) {
        return NULL;
    }
    if (version != 1) {
        PyErr_Format(PyExc_ValueError, "AliCore state version %d is not known", version);
        return NULL;
    }
    if (dict != Py_None) {
        PyObject *own = PyObject_GetAttrString((PyObject *)self, "__dict__");
        int failed = own == NULL || PyDict_Update(own, dict) < 0;
        Py_XDECREF(own);
        if (failed) {
            return NULL;
        }
    }
    /* the tunables, then a reset state with buffers, then the state */
    init_args = PySequence_Tuple(tunables);
    if (init_args == NULL) {
        return NULL;
    }
    r = AliCore_init(self, init_args, NULL) < 0 ? NULL : Py_None;
    Py_DECREF(init_args);
    if (r == NULL || ensure_capacity(self) < 0) {
        return NULL;
    }
    if (hist != Py_None) {
        if (doubles_from(hist, self->s_hist, 3, &count) < 0) {
            return NULL;
        }
        if (count != 3) {
            PyErr_SetString(PyExc_ValueError, "AliCore state: s history of 3 values expected");
            return NULL;
        }
        self->has_hist = 1;
    }
    if (doubles_from(caps, self->capacities, self->capacity_window, &count) < 0) {
        return NULL;
    }
    self->n_capacities = (int)count;
    if (doubles_from(plan, self->plan, self->plan_max_steps + 1, &count) < 0) {
        return NULL;
    }
    self->plan_start = 0;
    self->plan_len = count;
    self->plan_revision = plan_revision;
    self->plan_left_path = plan_left_path;
    self->steps = steps;
    if (revision != Py_None) {
        self->revision = PyLong_AsLongLong(revision);
        if (self->revision == -1 && PyErr_Occurred()) {
            return NULL;
        }
        self->has_revision = 1;
    }
    if (join != Py_None) {
        if (!PyArg_ParseTuple(join, "dd", &self->join0, &self->join1)) {
            return NULL;
        }
        self->has_join = 1;
    }
    if (old != Py_None) {
        PyObject *samples, *copy;
        long long offset;
        Py_ssize_t n;
        if (!PyArg_ParseTuple(old, "OLn", &samples, &offset, &n)) {
            return NULL;
        }
        copy = PySequence_List(samples);
        if (copy == NULL) {
            return NULL;
        }
        Py_XSETREF(self->old_samples, copy);
        self->old_offset = offset;
        self->old_n = n;
        self->has_old = 1;
    }
    self->join_off_path = join_off_path;
    self->axis_stop = axis_stop;
    self->joint_ramp = joint_ramp;
    self->line_end = line_end;
    self->straight_start = straight_start;
    self->rest_start = rest_start;
    self->bent_ahead = bent_ahead;
    Py_RETURN_NONE;
}

/* -- the type ------------------------------------------------------------------------------- */

static PyObject *
AliCore_new(PyTypeObject *type, PyObject *args, PyObject *kwds)
{
    AliCore *self = (AliCore *)type->tp_alloc(type, 0);
    if (self == NULL) {
        return NULL;
    }
    /* tp_alloc zeroes the object; the defaults of Ali until __init__ sets them */
    cache_init(&self->cache);
    cache_init(&self->old_cache);
    bounds_init(&self->bounds);
    self->final_share = 0.9;
    self->capacity_window = 5;
    self->newton_steps = 4;
    self->search_points = 24;
    self->plan_max_steps = 2000;
    self->replan_every = 1;
    self->reach_margin = 2.5;
    self->join_share = 0.25;
    self->reach_floor = 1.0;
    self->arrival_credit = 0.5;
    self->straight_reach_floor = 2.0;
    self->straight_arrival_credit = 0.0;
    self->beyond_reserve = 3.0;
    self->rescue_points = 12;
    self->rescue_halvings = 8;
    self->viable_depth = 4;
    self->wide_search = 1;
    self->viable_cubic_depth = 4;
    self->viable_margin = 0.03;
    self->straight_tolerance = 1e-9;
    self->joint_newton_steps = 1;
    self->rest_margin = 1.0;
    self->plan_factors_skipped = 2;
    self->line_share = 0.999999;
    self->line_newton_steps = 4;
    self->line_alignment = 1e-6;
    self->line_samples_after = 0;
    self->line_stop_at_rest = 1;
    self->rest_line_share = 0.9999;
    self->joint_final_share = 0.99;
    self->joint_straight_share = 0.9999;
    self->rest_stop_share = 1.0;
    self->rest_stop_recheck = 1;
    self->rest_newton_steps = 4;
    self->rest_onset_ramp = 1;
    self->joint_range_newton_steps = 4;
    self->recoverable = 1;
    self->plan_revision = -1;
    self->line_end = -1;
    return (PyObject *)self;
}

static int
read_float_tuple(PyObject *seq, double **out, int *count, const char *what)
{
    PyObject *fast = PySequence_Fast(seq, what);
    Py_ssize_t i, size;
    double *values;
    if (fast == NULL) {
        return -1;
    }
    size = PySequence_Fast_GET_SIZE(fast);
    values = PyMem_Malloc(sizeof(double) * (size_t)(size > 0 ? size : 1));
    if (values == NULL) {
        Py_DECREF(fast);
        PyErr_NoMemory();
        return -1;
    }
    for (i = 0; i < size; i++) {
        values[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(fast, i));
        if (values[i] == -1.0 && PyErr_Occurred()) {
            PyMem_Free(values);
            Py_DECREF(fast);
            return -1;
        }
    }
    Py_DECREF(fast);
    PyMem_Free(*out);
    *out = values;
    *count = (int)size;
    return 0;
}

/* AliCore(final_share, capacity_window, newton_steps, search_points, plan_jerk_factors,
           plan_max_steps, replan_every, reach_margin, geometry_fractions, join_share,
           reach_floor, arrival_credit, beyond_reserve, rescue_points, straight_tolerance,
           joint_newton_steps, rest_margin, plan_factors_skipped, line_share,
           line_newton_steps, line_alignment, rescue_halvings, viable_depth, viable_margin,
           wide_search, viable_cubic_depth, straight_reach_floor, straight_arrival_credit,
           line_samples_after, line_stop_at_rest, rest_line_share, joint_final_share,
           rest_stop_share, rest_stop_recheck, rest_newton_steps, rest_onset_ramp,
           joint_range_newton_steps, joint_straight_share, program_share[, recoverable]);
   program_share is a float or None, as in AliOptions; recoverable (default true): stage 3b */
static int
AliCore_init(AliCore *self, PyObject *args, PyObject *kwds)
{
    static char *names[] = {"final_share",    "capacity_window", "newton_steps",
                            "search_points",  "plan_jerk_factors", "plan_max_steps",
                            "replan_every",   "reach_margin",    "geometry_fractions",
                            "join_share",     "reach_floor",     "arrival_credit",
                            "beyond_reserve", "rescue_points",   "straight_tolerance",
                            "joint_newton_steps", "rest_margin", "plan_factors_skipped",
                            "line_share", "line_newton_steps", "line_alignment",
                            "rescue_halvings", "viable_depth", "viable_margin", "wide_search",
                            "viable_cubic_depth", "straight_reach_floor",
                            "straight_arrival_credit", "line_samples_after",
                            "line_stop_at_rest", "rest_line_share", "joint_final_share",
                            "rest_stop_share", "rest_stop_recheck", "rest_newton_steps",
                            "rest_onset_ramp", "joint_range_newton_steps",
                            "joint_straight_share", "program_share", "recoverable", NULL};
    double final_share, reach_margin, join_share, reach_floor, arrival_credit, beyond_reserve;
    double straight_tolerance, rest_margin, line_share, line_alignment, viable_margin;
    double straight_reach_floor, straight_arrival_credit, rest_line_share, joint_final_share;
    double rest_stop_share, joint_straight_share;
    int capacity_window, newton_steps, search_points, plan_max_steps, rescue_points;
    int joint_newton_steps, plan_factors_skipped, line_newton_steps, rescue_halvings, viable_depth;
    int wide_search, viable_cubic_depth, line_samples_after, line_stop_at_rest, rest_stop_recheck;
    int rest_newton_steps, rest_onset_ramp, joint_range_newton_steps, recoverable = 1;
    long long replan_every;
    PyObject *factors, *fractions, *program_share;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "diiiOiLdOddddididididiidpiddipdddpipidO|p", names,
                                     &final_share, &capacity_window, &newton_steps,
                                     &search_points, &factors, &plan_max_steps, &replan_every,
                                     &reach_margin, &fractions,
                                     &join_share, &reach_floor, &arrival_credit,
                                     &beyond_reserve, &rescue_points, &straight_tolerance,
                                     &joint_newton_steps, &rest_margin,
                                     &plan_factors_skipped, &line_share, &line_newton_steps,
                                     &line_alignment, &rescue_halvings, &viable_depth,
                                     &viable_margin, &wide_search, &viable_cubic_depth,
                                     &straight_reach_floor, &straight_arrival_credit,
                                     &line_samples_after, &line_stop_at_rest,
                                     &rest_line_share, &joint_final_share, &rest_stop_share,
                                     &rest_stop_recheck, &rest_newton_steps,
                                     &rest_onset_ramp, &joint_range_newton_steps,
                                     &joint_straight_share, &program_share, &recoverable)) {
        return -1;
    }
    if (capacity_window < 1 || newton_steps < 0 || search_points < 0 || plan_max_steps < 0 ||
        replan_every < 1 || rescue_points < 0 || joint_newton_steps < 0 ||
        plan_factors_skipped < 0 || line_newton_steps < 0 || rescue_halvings < 0 ||
        viable_depth < 0 || viable_depth > MAX_VIABLE_DEPTH || viable_cubic_depth < 0 ||
        viable_cubic_depth > MAX_VIABLE_DEPTH || line_samples_after < 0 ||
        rest_newton_steps < 0 || joint_range_newton_steps < 0) {
        PyErr_SetString(PyExc_ValueError,
                        "capacity_window and replan_every must be >= 1, newton_steps, "
                        "search_points, plan_max_steps, rescue_points, joint_newton_steps, "
                        "plan_factors_skipped, line_newton_steps, rescue_halvings, "
                        "viable_depth, viable_cubic_depth, line_samples_after, "
                        "rest_newton_steps and joint_range_newton_steps >= 0, "
                        "viable_depth and viable_cubic_depth <= 64");
        return -1;
    }
    if (program_share != Py_None) {
        double share = PyFloat_AsDouble(program_share);
        if (share == -1.0 && PyErr_Occurred()) {
            return -1;
        }
        self->program_share = share;
    }
    self->has_program_share = program_share != Py_None;
    self->recoverable = recoverable;
    if (read_float_tuple(factors, &self->plan_jerk_factors, &self->n_factors,
                         "plan_jerk_factors must be a sequence") < 0 ||
        read_float_tuple(fractions, &self->fractions, &self->n_fractions,
                         "geometry_fractions must be a sequence") < 0) {
        return -1;
    }
    self->final_share = final_share;
    self->capacity_window = capacity_window;
    self->newton_steps = newton_steps;
    self->search_points = search_points;
    self->plan_max_steps = plan_max_steps;
    self->replan_every = replan_every;
    self->reach_margin = reach_margin;
    self->join_share = join_share;
    self->reach_floor = reach_floor;
    self->arrival_credit = arrival_credit;
    self->beyond_reserve = beyond_reserve;
    self->rescue_points = rescue_points;
    self->straight_tolerance = straight_tolerance;
    self->joint_newton_steps = joint_newton_steps;
    self->rest_margin = rest_margin;
    self->plan_factors_skipped = plan_factors_skipped;
    self->line_share = line_share;
    self->line_newton_steps = line_newton_steps;
    self->line_alignment = line_alignment;
    self->rescue_halvings = rescue_halvings;
    self->viable_depth = viable_depth;
    self->viable_margin = viable_margin;
    self->wide_search = wide_search;
    self->viable_cubic_depth = viable_cubic_depth;
    self->straight_reach_floor = straight_reach_floor;
    self->straight_arrival_credit = straight_arrival_credit;
    self->line_samples_after = line_samples_after;
    self->line_stop_at_rest = line_stop_at_rest;
    self->rest_line_share = rest_line_share;
    self->joint_final_share = joint_final_share;
    self->joint_straight_share = joint_straight_share;
    self->rest_stop_share = rest_stop_share;
    self->rest_stop_recheck = rest_stop_recheck;
    self->rest_newton_steps = rest_newton_steps;
    self->rest_onset_ramp = rest_onset_ramp;
    self->joint_range_newton_steps = joint_range_newton_steps;
    /* buffers sized by the tunables are made at the first step */
    PyMem_Free(self->capacities);
    PyMem_Free(self->plan);
    PyMem_Free(self->plan_new);
    self->capacities = self->plan = self->plan_new = NULL;
    if (AliCore_reset(self, NULL) == NULL) {
        return -1;
    }
    Py_DECREF(Py_None);
    return 0;
}

static void
AliCore_dealloc(AliCore *self)
{
    Py_ssize_t i;
    cache_free(&self->cache);
    cache_free(&self->old_cache);
    bounds_free(&self->bounds);
    PyMem_Free(self->capacities);
    PyMem_Free(self->plan);
    PyMem_Free(self->plan_new);
    PyMem_Free(self->plan_jerk_factors);
    PyMem_Free(self->fractions);
    Py_CLEAR(self->old_samples);
    for (i = 0; i < self->n_active; i++) {
        Py_CLEAR(self->active[i]);
    }
    PyMem_Free(self->active);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyMethodDef AliCore_methods[] = {
    {"step", (PyCFunction)(void (*)(void))AliCore_step, METH_FASTCALL | METH_KEYWORDS,
     "step(path, q1, v1, a1, s_prev, limits) -> StepOutcome\n\n"
     "Compute braking step k = path.newest, bit for bit as pathstop.methods.ali.Ali.step."},
    {"step_from_history", (PyCFunction)(void (*)(void))AliCore_step_from_history,
     METH_FASTCALL | METH_KEYWORDS,
     "step_from_history(path, q1, q2, q3, s_prev, limits) -> StepOutcome\n\n"
     "step() with v1 = q1 - q2 and a1 = v1 - (q2 - q3) computed here."},
    {"start_from", (PyCFunction)(void (*)(void))AliCore_start_from, METH_FASTCALL,
     "Start the stop from s of the last three commands, newest first."},
    {"reset", (PyCFunction)AliCore_reset, METH_NOARGS,
     "Forget the path parameter history, the look-ahead plan and cached segments."},
    {"before_revision", (PyCFunction)AliCore_before_revision, METH_O,
     "Keep the path as it is before a revision, to blend from it onto the corrected one."},
    {"__getstate__", (PyCFunction)AliCore_getstate, METH_NOARGS,
     "The state, for copy and pickle (the segment caches are recomputed)."},
    {"__setstate__", (PyCFunction)AliCore_setstate, METH_O, "Restore a state of __getstate__."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject AliCoreType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "pathstop._ali_c.AliCore",
    .tp_basicsize = sizeof(AliCore),
    .tp_itemsize = 0,
    .tp_dealloc = (destructor)AliCore_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "The state and step of the robust arc-length interpolation \"ali\", compiled "
              "(see pathstop.methods.ali for the method).",
    .tp_methods = AliCore_methods,
    .tp_init = (initproc)AliCore_init,
    .tp_new = AliCore_new,
};

/* -- the helpers on their own, for tests of bit identity --------------------------------------- */

static PyObject *
list_from(const double *x, Py_ssize_t n)
{
    Py_ssize_t i;
    PyObject *out = PyList_New(n);
    if (out == NULL) {
        return NULL;
    }
    for (i = 0; i < n; i++) {
        PyObject *v = PyFloat_FromDouble(x[i]);
        if (v == NULL) {
            Py_DECREF(out);
            return NULL;
        }
        PyList_SET_ITEM(out, i, v);
    }
    return out;
}

/* segment(path, m): curve.segment(path, m) as computed here, a tuple of 6 lists */
static PyObject *
mod_segment(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    PathView p;
    long long m;
    PyObject *out = NULL;
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "segment(path, m) takes 2 arguments");
        return NULL;
    }
    if (arg_long(args[1], &m) < 0 || read_path(args[0], &p) < 0) {
        return NULL;
    }
    {
        Py_ssize_t j, n = p.n;
        double coef[6 * n];
        if (compute_segment(&p, m, coef) == 0 && (out = PyTuple_New(6)) != NULL) {
            for (j = 0; j < 6; j++) {
                PyObject *c = list_from(coef + j * n, n);
                if (c == NULL) {
                    Py_CLEAR(out);
                    break;
                }
                PyTuple_SET_ITEM(out, j, c);
            }
        }
    }
    Py_DECREF(p.samples);
    return out;
}

/* reduced_acceleration_limit(v_prev, a_prev, abar, jbar): final_stop's, as computed here */
static PyObject *
mod_reduced_acceleration_limit(PyObject *module, PyObject *args)
{
    double v, a, abar, jbar, r;
    if (!PyArg_ParseTuple(args, "dddd", &v, &a, &abar, &jbar)) {
        return NULL;
    }
    r = reduced_acceleration_limit(v, a, abar, jbar);
    if (PyErr_Occurred()) {
        return NULL;
    }
    return PyFloat_FromDouble(r);
}

/* axis_stop_velocities(v1, a1, acc, jerk): axis_stop's, as computed here */
static PyObject *
mod_axis_stop_velocities(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_ssize_t i, n;
    if (nargs != 4) {
        PyErr_SetString(PyExc_TypeError, "axis_stop_velocities takes 4 arguments");
        return NULL;
    }
    n = PyObject_Length(args[0]);
    if (n < 0) {
        return NULL;
    }
    {
        double v1[n + 1], a1[n + 1], acc[n + 1], jerk[n + 1], out[n + 1];
        if (read_vector(args[0], n, v1, "v1") < 0 || read_vector(args[1], n, a1, "a1") < 0 ||
            read_vector(args[2], n, acc, "acc") < 0 || read_vector(args[3], n, jerk, "jerk") < 0) {
            return NULL;
        }
        for (i = 0; i < n; i++) {
            out[i] = axis_stop_velocity(v1[i], a1[i], acc[i], jerk[i]);
        }
        if (PyErr_Occurred()) {
            return NULL;
        }
        return list_from(out, n);
    }
}

/* -- the stopper's diagnostics of every step (pathstop.stopper) ------------------------------ */

static PyObject *py_dist; /* math.dist */

/* the items of a list or tuple (borrowed), or a new list of any other sequence in *owned */
static PyObject **
row_items(PyObject *row, Py_ssize_t *size, PyObject **owned)
{
    *owned = NULL;
    if (!PyList_CheckExact(row) && !PyTuple_CheckExact(row)) {
        *owned = PySequence_Fast(row, "a sample must be a sequence");
        if (*owned == NULL) {
            return NULL;
        }
        row = *owned;
    }
    *size = PySequence_Fast_GET_SIZE(row);
    return PySequence_Fast_ITEMS(row);
}

/* the first n values of items into out */
static int
row_values(PyObject **items, Py_ssize_t n, double *out)
{
    Py_ssize_t i;
    for (i = 0; i < n; i++) {
        PyObject *x = items[i];
        if (PyFloat_CheckExact(x)) {
            out[i] = PyFloat_AS_DOUBLE(x);
        }
        else {
            out[i] = PyFloat_AsDouble(x);
            if (out[i] == -1.0 && PyErr_Occurred()) {
                return -1;
            }
        }
    }
    return 0;
}

/* samples[i] with Python's indexing (a negative i counts from the end), borrowed */
static PyObject *
list_item(PyObject *samples, long long i)
{
    Py_ssize_t len = PyList_GET_SIZE(samples);
    if (i < 0) {
        i += len;
    }
    if (i < 0 || i >= len) {
        PyErr_SetString(PyExc_IndexError, "list index out of range");
        return NULL;
    }
    return PyList_GET_ITEM(samples, (Py_ssize_t)i);
}

/* desired_ratio(samples, abar, jbar, vbar): pathstop.stopper.desired_ratio, the same bits.
   Over the axes of zip(d0, d1, d2, d3, abar, jbar) (the shortest of them), then, with vbar, of
   zip(d0, d1, vbar), as the Python loops run. */
static PyObject *
desired_ratios(PyObject *const *args, int shares)
{
    PyObject *samples, *rows[4], *owned[6] = {NULL, NULL, NULL, NULL, NULL, NULL}, **items[6];
    PyObject *result = NULL;
    Py_ssize_t len, size[6], i, n, nv = 0;
    int with_vbar, k;
    samples = args[0];
    if (!PyList_Check(samples)) {
        PyErr_SetString(PyExc_TypeError, "samples must be a list");
        return NULL;
    }
    len = PyList_GET_SIZE(samples);
    if (len == 0) {
        PyErr_SetString(PyExc_IndexError, "list index out of range");
        return NULL;
    }
    /* d0 = samples[-1], d1 = samples[-2] (or d0), d2 = samples[-3] (or d1), d3 = ... */
    rows[0] = PyList_GET_ITEM(samples, len - 1);
    for (k = 1; k < 4; k++) {
        rows[k] = len > k ? PyList_GET_ITEM(samples, len - 1 - k) : rows[k - 1];
    }
    with_vbar = !shares && args[3] != Py_None;
    for (k = 0; k < 6; k++) {
        PyObject *seq = k < 4 ? rows[k] : args[k - 3];
        items[k] = row_items(seq, &size[k], &owned[k]);
        if (items[k] == NULL) {
            goto done;
        }
    }
    n = size[0];
    for (k = 1; k < 6; k++) {
        n = size[k] < n ? size[k] : n;
    }
    {
        PyObject *vowned = NULL, **vitems = NULL;
        Py_ssize_t vsize = 0, m = size[0];
        double d[4][m + 1], abar[n + 1], jbar[n + 1], vbar[m + 1];
        double worst = 0.0, jerk_worst = 0.0, w, a, r;
        if (with_vbar) {
            vitems = row_items(args[3], &vsize, &vowned);
            if (vitems == NULL) {
                goto done;
            }
            nv = size[0] < size[1] ? size[0] : size[1];
            nv = vsize < nv ? vsize : nv;
        }
        for (k = 0; k < 4; k++) {
            /* d0 and d1 also for the velocities, of nv <= len(d0) axes */
            if (row_values(items[k], k < 2 && nv > n ? nv : n, d[k]) < 0) {
                Py_XDECREF(vowned);
                goto done;
            }
        }
        if (row_values(items[4], n, abar) < 0 || row_values(items[5], n, jbar) < 0 ||
            (with_vbar && row_values(vitems, nv, vbar) < 0)) {
            Py_XDECREF(vowned);
            goto done;
        }
        Py_XDECREF(vowned);
        for (i = 0; i < n; i++) {
            w = d[1][i] - d[2][i];
            a = (d[0][i] - d[1][i]) - w; /* a(k) = v(k) - v(k-1) */
            r = py_div(fabs(a), abar[i]);
            if (r > worst) {
                worst = r;
            }
            r = py_div(fabs(a - (w - (d[2][i] - d[3][i]))), jbar[i]); /* j(k) = a(k) - a(k-1) */
            if (r > worst) {
                worst = r;
            }
            if (r > jerk_worst) {
                jerk_worst = r;
            }
        }
        for (i = 0; i < nv; i++) {
            r = py_div(fabs(d[0][i] - d[1][i]), vbar[i]);
            if (r > worst) {
                worst = r;
            }
        }
        if (!PyErr_Occurred()) {
            result = shares ? Py_BuildValue("(dd)", worst, jerk_worst) : PyFloat_FromDouble(worst);
        }
    }
done:
    for (k = 0; k < 6; k++) {
        Py_XDECREF(owned[k]);
    }
    return result;
}

static PyObject *
mod_desired_ratio(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 4) {
        PyErr_SetString(PyExc_TypeError, "desired_ratio(samples, abar, jbar, vbar) takes 4 "
                                         "arguments");
        return NULL;
    }
    return desired_ratios(args, 0);
}

/* desired_shares(samples, abar, jbar): pathstop.stopper.desired_shares, the same bits */
static PyObject *
mod_desired_shares(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    PyObject *with_none[4];
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "desired_shares(samples, abar, jbar) takes 3 arguments");
        return NULL;
    }
    with_none[0] = args[0];
    with_none[1] = args[1];
    with_none[2] = args[2];
    with_none[3] = Py_None;
    return desired_ratios(with_none, 1);
}

/* pathstop.path.point_to_segments(q, samples, first, last), with the row values read here */
static int
segments_distance(const double *q, Py_ssize_t nq, PyObject *samples, long long first,
                  long long last, double *distance, long long *nearest)
{
    double best = INFINITY;
    long long m, stop = last > first + 1 ? last : first + 1;
    *nearest = first;
    for (m = first; m < stop; m++) {
        PyObject *ra = list_item(samples, m), *rb, *oa, *ob, **ia, **ib;
        Py_ssize_t sa, sb, n, i;
        double rr = 0.0, re = 0.0, ee = 0.0, t, d2;
        if (ra == NULL) {
            return -1;
        }
        rb = m < last ? list_item(samples, m + 1) : ra;
        if (rb == NULL) {
            return -1;
        }
        ia = row_items(ra, &sa, &oa);
        if (ia == NULL) {
            return -1;
        }
        ib = row_items(rb, &sb, &ob);
        if (ib == NULL) {
            Py_XDECREF(oa);
            return -1;
        }
        n = nq < sa ? nq : sa;
        n = sb < n ? sb : n;
        {
            double a[n + 1], b[n + 1];
            int error = row_values(ia, n, a) < 0 || row_values(ib, n, b) < 0;
            Py_XDECREF(oa);
            Py_XDECREF(ob);
            if (error) {
                return -1;
            }
            for (i = 0; i < n; i++) {
                double r = q[i] - a[i], e = b[i] - a[i];
                rr += r * r;
                re += r * e;
                ee += e * e;
            }
        }
        t = ee > 0.0 ? re / ee : 0.0;
        t = t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
        d2 = rr - t * (2.0 * re - t * ee);
        if (d2 < best) {
            best = d2;
            *nearest = m;
        }
    }
    *distance = best > 0.0 ? sqrt(best) : 0.0;
    return 0;
}

static inline long long
ll_min(long long a, long long b)
{
    return b < a ? b : a;
}

static inline long long
ll_max(long long a, long long b)
{
    return b > a ? b : a;
}

/* math.dist(q, x) */
static int
call_dist(PyObject *q, PyObject *x, double *out)
{
    PyObject *argv[2] = {q, x};
    PyObject *d = PyObject_Vectorcall(py_dist, argv, 2, NULL);
    if (d == NULL) {
        return -1;
    }
    *out = PyFloat_AsDouble(d);
    Py_DECREF(d);
    return (*out == -1.0 && PyErr_Occurred()) ? -1 : 0;
}

/* the tuple (d, nearest) */
static PyObject *
distance_result(double d, long long nearest)
{
    PyObject *out = PyTuple_New(2), *x;
    if (out == NULL) {
        return NULL;
    }
    if ((x = PyFloat_FromDouble(d)) == NULL) {
        Py_DECREF(out);
        return NULL;
    }
    PyTuple_SET_ITEM(out, 0, x);
    if ((x = PyLong_FromLongLong(nearest)) == NULL) {
        Py_DECREF(out);
        return NULL;
    }
    PyTuple_SET_ITEM(out, 1, x);
    return out;
}

/* path_distance(q, samples, offset, end, s, tolerance, near): pathstop.stopper.path_distance,
   the same bits (math.dist itself for the distance to a point) */
static PyObject *
mod_path_distance(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    PyObject *q, *samples, *qowned, **qitems;
    long long offset, end, near, last, m, first, nearest = -1;
    double s, tolerance, d;
    Py_ssize_t nq;
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "path_distance(q, samples, offset, end, s, tolerance, "
                                         "near) takes 7 arguments");
        return NULL;
    }
    q = args[0];
    samples = args[1];
    if (!PyList_Check(samples)) {
        PyErr_SetString(PyExc_TypeError, "samples must be a list");
        return NULL;
    }
    if (arg_long(args[2], &offset) < 0 || arg_long(args[3], &end) < 0 ||
        arg_double(args[4], &s) < 0 || arg_double(args[5], &tolerance) < 0 ||
        arg_long(args[6], &near) < 0) {
        return NULL;
    }
    last = end - offset;
    if (s == s) {
        if (py_floor(s, &m) < 0) {
            return NULL;
        }
        if (m >= end) {
            PyObject *x = list_item(samples, last);
            if (x == NULL || call_dist(q, x, &d) < 0) {
                return NULL;
            }
        }
        else {
            /* the polyline's point at s: a + f * (b - a) over zip(a, b) */
            PyObject *ra = list_item(samples, m - offset), *rb, *oa, *ob, **ia, **ib, *point;
            Py_ssize_t sa, sb, n, i;
            double f = s - (double)m;
            int error;
            if (ra == NULL || (rb = list_item(samples, m + 1 - offset)) == NULL) {
                return NULL;
            }
            if ((ia = row_items(ra, &sa, &oa)) == NULL) {
                return NULL;
            }
            if ((ib = row_items(rb, &sb, &ob)) == NULL) {
                Py_XDECREF(oa);
                return NULL;
            }
            n = sb < sa ? sb : sa;
            {
                double a[n + 1], b[n + 1];
                error = row_values(ia, n, a) < 0 || row_values(ib, n, b) < 0;
                Py_XDECREF(oa);
                Py_XDECREF(ob);
                point = error ? NULL : PyTuple_New(n);
                if (point == NULL) {
                    return NULL;
                }
                for (i = 0; i < n; i++) {
                    PyObject *x = PyFloat_FromDouble(a[i] + f * (b[i] - a[i]));
                    if (x == NULL) {
                        Py_DECREF(point);
                        return NULL;
                    }
                    PyTuple_SET_ITEM(point, i, x);
                }
            }
            error = call_dist(q, point, &d) < 0;
            Py_DECREF(point);
            if (error) {
                return NULL;
            }
        }
        if (d <= tolerance) {
            return distance_result(d, nearest);
        }
        first = ll_min(ll_max(m - 2 - offset, 0), last);
        last = ll_min(ll_max(m + 3 - offset, first), last);
    }
    else {
        first = ll_min(ll_max(near - 1 - offset, 0), last);
        last = ll_min(first + 9, last);
    }
    if ((qitems = row_items(q, &nq, &qowned)) == NULL) {
        return NULL;
    }
    {
        double qv[nq + 1];
        int error = row_values(qitems, nq, qv) < 0;
        Py_XDECREF(qowned);
        if (error || segments_distance(qv, nq, samples, first, last, &d, &nearest) < 0) {
            return NULL;
        }
    }
    return distance_result(d, nearest + offset);
}

static PyObject *ndarray_type; /* numpy.ndarray */

/* plain_sample(q_d_k, n): ``q_d_k.tolist()`` if q_d_k is a numpy.ndarray of native float64 and
   shape (n,) with finite entries, else None (pathstop.stopper.Stopper._read_sample decides) */
static PyObject *
mod_plain_sample(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer view;
    Py_ssize_t n, i;
    PyObject *out;
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "plain_sample(q_d_k, n) takes 2 arguments");
        return NULL;
    }
    n = PyLong_AsSsize_t(args[1]);
    if (n == -1 && PyErr_Occurred()) {
        return NULL;
    }
    if ((PyObject *)Py_TYPE(args[0]) != ndarray_type) {
        Py_RETURN_NONE;
    }
    if (PyObject_GetBuffer(args[0], &view, PyBUF_RECORDS_RO) < 0) {
        PyErr_Clear();
        Py_RETURN_NONE;
    }
    if (view.ndim != 1 || view.shape[0] != n || view.itemsize != (Py_ssize_t)sizeof(double) ||
        view.format == NULL || strcmp(view.format, "d") != 0) {
        PyBuffer_Release(&view);
        Py_RETURN_NONE;
    }
    {
        double x[n + 1];
        const char *at = (const char *)view.buf;
        for (i = 0; i < n; i++) {
            memcpy(&x[i], at + i * view.strides[0], sizeof(double));
        }
        PyBuffer_Release(&view);
        for (i = 0; i < n; i++) {
            if (!isfinite(x[i])) {
                Py_RETURN_NONE;
            }
        }
        out = list_from(x, n);
    }
    return out;
}

static PyMethodDef module_methods[] = {
    {"segment", (PyCFunction)(void (*)(void))mod_segment, METH_FASTCALL,
     "segment(path, m): pathstop.curve.segment as the compiled core computes it."},
    {"reduced_acceleration_limit", mod_reduced_acceleration_limit, METH_VARARGS,
     "reduced_acceleration_limit(v_prev, a_prev, abar, jbar): as the compiled core computes "
     "pathstop.final_stop.reduced_acceleration_limit."},
    {"axis_stop_velocities", (PyCFunction)(void (*)(void))mod_axis_stop_velocities,
     METH_FASTCALL,
     "axis_stop_velocities(v1, a1, acc, jerk): pathstop.methods.axis_stop's, as the compiled "
     "core computes it."},
    {"desired_ratio", (PyCFunction)(void (*)(void))mod_desired_ratio, METH_FASTCALL,
     "desired_ratio(samples, abar, jbar, vbar): pathstop.stopper.desired_ratio, compiled."},
    {"desired_shares", (PyCFunction)(void (*)(void))mod_desired_shares, METH_FASTCALL,
     "desired_shares(samples, abar, jbar): pathstop.stopper.desired_shares, compiled."},
    {"plain_sample", (PyCFunction)(void (*)(void))mod_plain_sample, METH_FASTCALL,
     "plain_sample(q_d_k, n): q_d_k.tolist() for a finite float64 array of shape (n,), else "
     "None."},
    {"path_distance", (PyCFunction)(void (*)(void))mod_path_distance, METH_FASTCALL,
     "path_distance(q, samples, offset, end, s, tolerance, near): "
     "pathstop.stopper.path_distance, compiled."},
    {NULL, NULL, 0, NULL},
};

/* -- the module ----------------------------------------------------------------------------- */

static PyObject *
import_attr(const char *module, const char *name)
{
    PyObject *m = PyImport_ImportModule(module), *x;
    if (m == NULL) {
        return NULL;
    }
    x = PyObject_GetAttrString(m, name);
    Py_DECREF(m);
    return x;
}

static struct PyModuleDef ali_c_module = {
    PyModuleDef_HEAD_INIT,
    "pathstop._ali_c",
    "Compiled core of the \"ali\" braking method (bit for bit pathstop.methods.ali.Ali).",
    -1,
    module_methods,
};

PyMODINIT_FUNC
PyInit__ali_c(void)
{
    PyObject *m, *kind;
    PyTypeObject *outcome;
    if (PyType_Ready(&AliCoreType) < 0) {
        return NULL;
    }
#define INTERN(var, text)                                                                      \
    if ((var = PyUnicode_InternFromString(text)) == NULL) return NULL
    INTERN(str_samples, "samples");
    INTERN(str_offset, "offset");
    INTERN(str_revision, "revision");
    INTERN(str_share, "share");
    INTERN(str_jerk_share, "jerk_share");
    INTERN(str_n_axes, "n_axes");
    INTERN(str_acc_target, "acc_target");
    INTERN(str_jerk_target, "jerk_target");
    INTERN(str_acc_check, "acc_check");
    INTERN(str_jerk_check, "jerk_check");
    INTERN(str_final_stop, "final_stop");
#undef INTERN
    StepOutcome_type = import_attr("pathstop.methods.base", "StepOutcome");
    ActiveConstraint_type = import_attr("pathstop.status", "ActiveConstraint");
    kind = import_attr("pathstop.status", "ConstraintKind");
    if (StepOutcome_type == NULL || ActiveConstraint_type == NULL || kind == NULL) {
        Py_XDECREF(kind);
        return NULL;
    }
    kind_acc = PyObject_GetAttrString(kind, "ACCELERATION");
    kind_jerk = PyObject_GetAttrString(kind, "JERK");
    Py_DECREF(kind);
    py_steps_for_ratio = import_attr("pathstop.final_stop", "_steps_for_ratio");
    py_reduced_limit = import_attr("pathstop.final_stop", "reduced_acceleration_limit");
    py_reduced_limits = import_attr("pathstop.final_stop", "reduced_acceleration_limits");
    py_ramp_down_loss = import_attr("pathstop.methods.axis_stop", "_ramp_down_loss");
    py_dist = import_attr("math", "dist");
    ndarray_type = import_attr("numpy", "ndarray");
    if (kind_acc == NULL || kind_jerk == NULL || py_steps_for_ratio == NULL ||
        py_reduced_limit == NULL || py_reduced_limits == NULL || py_ramp_down_loss == NULL ||
        py_dist == NULL || ndarray_type == NULL) {
        return NULL;
    }
    /* StepOutcome is a NamedTuple: a tuple subclass without instance dict; it is allocated as
       tuple.__new__ allocates it (from Python 3.14 tuples cache their hash: call the class) */
    outcome = (PyTypeObject *)StepOutcome_type;
    outcome_fast_alloc = PY_VERSION_HEX < 0x030E0000 && PyType_Check(StepOutcome_type) &&
                         PyType_IsSubtype(outcome, &PyTuple_Type) &&
                         outcome->tp_basicsize == PyTuple_Type.tp_basicsize &&
                         outcome->tp_itemsize == PyTuple_Type.tp_itemsize &&
                         outcome->tp_dictoffset == 0;
    m = PyModule_Create(&ali_c_module);
    if (m == NULL) {
        return NULL;
    }
    Py_INCREF(&AliCoreType);
    if (PyModule_AddObject(m, "AliCore", (PyObject *)&AliCoreType) < 0) {
        Py_DECREF(&AliCoreType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
