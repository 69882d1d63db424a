/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * The per-update numerics of stance contacts, each in one call: which contacts move faster than
 * the slip threshold, contact forces from joint efforts, the base twist that brings the stance
 * contacts to rest (leg odometry), and what the joint velocities' noise adds to its covariance.
 *
 * The two least squares are normal equations of a few unknowns (6 to 48) solved by Cholesky.
 * From Python each is a dozen numpy and Eigen calls of a few microseconds apiece, more than the
 * arithmetic; here it is one call. An ill-conditioned system returns a refusal, and the caller
 * falls back to a pivoting QR (contacts.py), which also serves where this module is not built.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "_cholesky.h"

#define MAX_UNKNOWNS 64
#define MAX_JOINTS 512
#define BASE 6

/* Write (L L^T)^-1 into inverse (n x n, row-major). */
static void cholesky_inverse(int n, const double *l, double *inverse)
{
    double column[MAX_UNKNOWNS];
    for (int j = 0; j < n; ++j) {
        memset(column, 0, sizeof(double) * (size_t)n);
        column[j] = 1.0;
        cholesky_solve(n, l, column);
        for (int i = 0; i < n; ++i) {
            inverse[i * n + j] = column[i];
        }
    }
}

static int get_buffer(PyObject *object, Py_buffer *view, int writable, const char *what)
{
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(object, view, flags) < 0) {
        return -1;
    }
    /* "d", or "<d" / "=d" (the messages' little-endian float64 views, on a little-endian host) */
    const char *format = view->format;
    if (format != NULL && (format[0] == '<' || format[0] == '=')) {
        ++format;
    }
    if (view->itemsize != sizeof(double) || format == NULL || strcmp(format, "d")) {
        PyErr_Format(PyExc_TypeError, "%s: C-contiguous float64 needed", what);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static Py_ssize_t doubles(const Py_buffer *view)
{
    return view->len / (Py_ssize_t)sizeof(double);
}

/* (A A^T) f = A (h - tau)[6:], A = stacked[:, 6:]: every force into f, and each contact's
 * normal component f[rows * i + 2] into normal[i]. Return 1, 0 where singular, -1 on error. */
static int solve_forces(const Py_buffer *stacked, const Py_buffer *effects,
                        const Py_buffer *efforts, Py_ssize_t rows, Py_buffer *out,
                        Py_buffer *normal_out)
{
    const Py_ssize_t m = doubles(out), nv = doubles(effects), joints = nv - BASE;
    const double *s = stacked->buf, *h = effects->buf, *tau = efforts->buf;
    double *f = out->buf, *normal_forces = normal_out->buf;
    double normal[MAX_UNKNOWNS * MAX_UNKNOWNS], explained[512];

    if (m > MAX_UNKNOWNS || joints > 512 || joints < 0 || doubles(stacked) != m * nv
            || doubles(efforts) != nv || rows < 3 || m % rows != 0
            || doubles(normal_out) != m / rows) {
        PyErr_SetString(PyExc_ValueError, "forces: stacked m x nv (m <= 64, nv <= 518), effects "
                                          "and efforts nv, out m, normal m / rows float64s");
        return -1;
    }
    for (Py_ssize_t c = 0; c < joints; ++c) {
        explained[c] = h[BASE + c] - tau[BASE + c];
    }
    for (Py_ssize_t i = 0; i < m; ++i) {
        const double *row_i = s + i * nv + BASE;
        double sum = 0.0;
        for (Py_ssize_t c = 0; c < joints; ++c) {
            sum += row_i[c] * explained[c];
        }
        f[i] = sum;
        for (Py_ssize_t j = 0; j <= i; ++j) {
            const double *row_j = s + j * nv + BASE;
            double dot = 0.0;
            for (Py_ssize_t c = 0; c < joints; ++c) {
                dot += row_i[c] * row_j[c];
            }
            normal[i * m + j] = normal[j * m + i] = dot;
        }
    }
    if (cholesky((int)m, normal) < 0) {
        return 0;
    }
    cholesky_solve((int)m, normal, f);
    for (Py_ssize_t i = 0; i < m / rows; ++i) {
        normal_forces[i] = f[i * rows + 2];
    }
    return 1;
}

/* Least squares of A x = -J_j v_j over the base block (6 unknowns), or over its linear part
 * given the angular velocity (3): the twist, and its covariance s^2 (A^T A)^-1 with s^2 the
 * residual variance per row, at least `floor`; a given angular velocity gets `unmeasured` on
 * the diagonal. Return 0, or -1 where A^T A is singular. */
static int solve_base(const Py_buffer *stacked, const Py_buffer *velocity,
                      const double *angular, double floor, double unmeasured, double *twist,
                      double *covariance)
{
    const Py_ssize_t nv = doubles(velocity), m = doubles(stacked) / nv;
    const double *s = stacked->buf, *v = velocity->buf;
    const int n = angular == NULL ? 6 : 3;
    double moved[MAX_UNKNOWNS * 2], normal[36], inverse[36], x[6], rss = 0.0, variance;

    if (m > 2 * MAX_UNKNOWNS) {
        PyErr_SetString(PyExc_ValueError, "base_twist: at most 128 rows");
        return -2;
    }
    for (Py_ssize_t r = 0; r < m; ++r) {
        const double *row = s + r * nv;
        double sum = 0.0;
        for (Py_ssize_t c = BASE; c < nv; ++c) {
            sum += row[c] * v[c];
        }
        if (angular != NULL) {
            sum += row[3] * angular[0] + row[4] * angular[1] + row[5] * angular[2];
        }
        moved[r] = sum;
    }
    for (int i = 0; i < n; ++i) {
        double sum = 0.0;
        for (Py_ssize_t r = 0; r < m; ++r) {
            sum -= s[r * nv + i] * moved[r];
        }
        x[i] = sum;
        for (int j = 0; j <= i; ++j) {
            double dot = 0.0;
            for (Py_ssize_t r = 0; r < m; ++r) {
                dot += s[r * nv + i] * s[r * nv + j];
            }
            normal[i * n + j] = normal[j * n + i] = dot;
        }
    }
    if (cholesky(n, normal) < 0) {
        return -1;
    }
    cholesky_solve(n, normal, x);
    cholesky_inverse(n, normal, inverse);
    for (Py_ssize_t r = 0; r < m; ++r) {
        double residual = moved[r];
        for (int i = 0; i < n; ++i) {
            residual += s[r * nv + i] * x[i];
        }
        rss += residual * residual;
    }
    variance = m > n ? fmax(rss / (double)(m - n), floor) : floor;
    memset(covariance, 0, sizeof(double) * 36);
    for (int i = 0; i < n; ++i) {
        twist[i] = x[i];
        for (int j = 0; j < n; ++j) {
            covariance[i * 6 + j] = inverse[i * n + j] * variance;
        }
    }
    if (angular != NULL) {
        for (int i = 0; i < 3; ++i) {
            twist[3 + i] = angular[i];
            covariance[(3 + i) * 6 + 3 + i] = unmeasured;
        }
    }
    return 0;
}

/* covariance += W diag(variance) W^T, W = (A^T A)^-1 A^T B with A = stacked[:, :6] and
 * B = stacked[:, 6:]: the fitted twist is -W v_j, so the joint velocities' noise adds this.
 * Return 0, or -1 where A^T A is singular (the same test as solve_base). */
static int add_joint_noise(const Py_buffer *stacked, const Py_buffer *variance,
                           double *covariance)
{
    const Py_ssize_t joints = doubles(variance), nv = joints + BASE, m = doubles(stacked) / nv;
    const double *s = stacked->buf, *sigma = variance->buf;
    double normal[36], column[6], w[6 * MAX_JOINTS];

    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j <= i; ++j) {
            double dot = 0.0;
            for (Py_ssize_t r = 0; r < m; ++r) {
                dot += s[r * nv + i] * s[r * nv + j];
            }
            normal[i * 6 + j] = normal[j * 6 + i] = dot;
        }
    }
    if (cholesky(6, normal) < 0) {
        return -1;
    }
    for (Py_ssize_t c = 0; c < joints; ++c) {
        for (int i = 0; i < 6; ++i) {
            double dot = 0.0;
            for (Py_ssize_t r = 0; r < m; ++r) {
                dot += s[r * nv + i] * s[r * nv + BASE + c];
            }
            column[i] = dot;
        }
        cholesky_solve(6, normal, column);
        for (int i = 0; i < 6; ++i) {
            w[i * joints + c] = column[i];
        }
    }
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j <= i; ++j) {
            double sum = 0.0;
            for (Py_ssize_t c = 0; c < joints; ++c) {
                sum += w[i * joints + c] * sigma[c] * w[j * joints + c];
            }
            covariance[i * 6 + j] += sum;
            if (j != i) {
                covariance[j * 6 + i] += sum;
            }
        }
    }
    return 0;
}

static PyObject *forces(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer stacked, effects, efforts, out, normal;
    Py_ssize_t rows;
    int status = -1;

    (void)module;
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError,
                        "forces(stacked, effects, efforts, rows, out, normal) takes 6 arguments");
        return NULL;
    }
    rows = PyLong_AsSsize_t(args[3]);
    if (rows == -1 && PyErr_Occurred()) {
        return NULL;
    }
    if (get_buffer(args[0], &stacked, 0, "stacked") < 0) {
        return NULL;
    }
    if (get_buffer(args[1], &effects, 0, "effects") < 0) {
        goto release_stacked;
    }
    if (get_buffer(args[2], &efforts, 0, "efforts") < 0) {
        goto release_effects;
    }
    if (get_buffer(args[4], &out, 1, "out") < 0) {
        goto release_efforts;
    }
    if (get_buffer(args[5], &normal, 1, "normal") < 0) {
        goto release_out;
    }
    status = solve_forces(&stacked, &effects, &efforts, rows, &out, &normal);
    PyBuffer_Release(&normal);
release_out:
    PyBuffer_Release(&out);
release_efforts:
    PyBuffer_Release(&efforts);
release_effects:
    PyBuffer_Release(&effects);
release_stacked:
    PyBuffer_Release(&stacked);
    if (status < 0) {
        return NULL;
    }
    return PyBool_FromLong(status);
}

static PyObject *base_twist(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer stacked, velocity, angular, twist, inverse;
    int with_angular, status = -2;
    double floor, unmeasured;

    (void)module;
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "base_twist(stacked, v, angular, floor, unmeasured, "
                                         "twist, covariance) takes 7 arguments");
        return NULL;
    }
    floor = PyFloat_AsDouble(args[3]);
    unmeasured = PyFloat_AsDouble(args[4]);
    if (PyErr_Occurred()) {
        return NULL;
    }
    with_angular = args[2] != Py_None;
    if (get_buffer(args[0], &stacked, 0, "stacked") < 0) {
        return NULL;
    }
    if (get_buffer(args[1], &velocity, 0, "v") < 0) {
        goto release_stacked;
    }
    if (with_angular && get_buffer(args[2], &angular, 0, "angular") < 0) {
        goto release_velocity;
    }
    if (get_buffer(args[5], &twist, 1, "twist") < 0) {
        goto release_angular;
    }
    if (get_buffer(args[6], &inverse, 1, "covariance") < 0) {
        goto release_twist;
    }
    if (doubles(&velocity) <= BASE || doubles(&stacked) % doubles(&velocity) != 0
            || doubles(&twist) != 6 || doubles(&inverse) != 36
            || (with_angular && doubles(&angular) != 3)) {
        PyErr_SetString(PyExc_ValueError, "base_twist: stacked k x nv, v nv, angular 3 or None, "
                                          "twist 6, covariance 36 float64s");
    } else {
        status = solve_base(&stacked, &velocity, with_angular ? angular.buf : NULL, floor,
                            unmeasured, twist.buf, inverse.buf);
    }
    PyBuffer_Release(&inverse);
release_twist:
    PyBuffer_Release(&twist);
release_angular:
    if (with_angular) {
        PyBuffer_Release(&angular);
    }
release_velocity:
    PyBuffer_Release(&velocity);
release_stacked:
    PyBuffer_Release(&stacked);
    if (PyErr_Occurred()) {
        return NULL;
    }
    return PyBool_FromLong(status == 0);
}

static PyObject *joint_noise(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer stacked, variance, covariance;
    int status = -2;

    (void)module;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError,
                        "joint_noise(stacked, variance, covariance) takes 3 arguments");
        return NULL;
    }
    if (get_buffer(args[0], &stacked, 0, "stacked") < 0) {
        return NULL;
    }
    if (get_buffer(args[1], &variance, 0, "variance") < 0) {
        goto release_stacked;
    }
    if (get_buffer(args[2], &covariance, 1, "covariance") < 0) {
        goto release_variance;
    }
    if (doubles(&variance) > MAX_JOINTS || doubles(&covariance) != 36
            || doubles(&stacked) % (doubles(&variance) + BASE) != 0
            || doubles(&stacked) / (doubles(&variance) + BASE) < BASE) {
        PyErr_SetString(PyExc_ValueError, "joint_noise: stacked m x (6 + n) (m >= 6), variance n "
                                          "(n <= 512), covariance 36 float64s");
    } else {
        status = add_joint_noise(&stacked, &variance, covariance.buf);
    }
    PyBuffer_Release(&covariance);
release_variance:
    PyBuffer_Release(&variance);
release_stacked:
    PyBuffer_Release(&stacked);
    if (PyErr_Occurred()) {
        return NULL;
    }
    return PyBool_FromLong(status == 0);
}

/* contacts_above_speed(residual, rows, threshold_squared) -> int: bit i set where contact i's rows of
 * the stacked residual have a squared norm above the threshold. */
static PyObject *contacts_above_speed(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer residual;
    Py_ssize_t rows, count;
    double threshold;
    unsigned long long mask = 0;

    (void)module;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError,
                        "contacts_above_speed(residual, rows, threshold_squared) takes 3 arguments");
        return NULL;
    }
    rows = PyLong_AsSsize_t(args[1]);
    threshold = PyFloat_AsDouble(args[2]);
    if (PyErr_Occurred()) {
        return NULL;
    }
    if (get_buffer(args[0], &residual, 0, "residual") < 0) {
        return NULL;
    }
    count = rows > 0 ? doubles(&residual) / rows : 0;
    if (rows <= 0 || doubles(&residual) % rows != 0 || count > 64) {
        PyBuffer_Release(&residual);
        PyErr_SetString(PyExc_ValueError, "contacts_above_speed: rows > 0 dividing the residual, "
                                          "at most 64 contacts");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        const double *r = (const double *)residual.buf + i * rows;
        double sum = 0.0;
        for (Py_ssize_t k = 0; k < rows; ++k) {
            sum += r[k] * r[k];
        }
        if (sum > threshold) {
            mask |= 1ULL << i;
        }
    }
    PyBuffer_Release(&residual);
    return PyLong_FromUnsignedLongLong(mask);
}

static PyMethodDef methods[] = {
    {"contacts_above_speed", (PyCFunction)(void (*)(void))contacts_above_speed, METH_FASTCALL,
     "contacts_above_speed(residual, rows, threshold_squared) -> int: bit i set where contact i's\n"
     "rows of the stacked residual have a squared norm above threshold_squared."},
    {"forces", (PyCFunction)(void (*)(void))forces, METH_FASTCALL,
     "forces(stacked, effects, efforts, rows, out, normal) -> bool: solve (A A^T) f =\n"
     "A (effects - efforts)[6:], A = stacked[:, 6:], into out, and each contact's f[2] into\n"
     "normal; False (both undefined) where A A^T is singular."},
    {"base_twist", (PyCFunction)(void (*)(void))base_twist, METH_FASTCALL,
     "base_twist(stacked, v, angular, floor, unmeasured, twist, covariance) -> bool: least\n"
     "squares of stacked[:, :6] x = -stacked[:, 6:] v[6:] (of its first 3 columns where the\n"
     "angular velocity is given); twist gets x, covariance (6 x 6) s^2 (A^T A)^-1 with s^2 the\n"
     "residual variance per row (at least floor), unmeasured on a given angular velocity's\n"
     "diagonal. False where A^T A is singular."},
    {"joint_noise", (PyCFunction)(void (*)(void))joint_noise, METH_FASTCALL,
     "joint_noise(stacked, variance, covariance) -> bool: add W diag(variance) W^T to the 6 x 6\n"
     "covariance, W = (A^T A)^-1 A^T B, A = stacked[:, :6], B = stacked[:, 6:]; False (nothing\n"
     "added) where A^T A is singular."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_stance",
    "The per-update numerics of stance contacts, each in one call.", -1, methods,
};

PyMODINIT_FUNC PyInit__stance(void)
{
    return PyModule_Create(&module);
}
