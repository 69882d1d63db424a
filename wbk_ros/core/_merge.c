/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * One input's values merged into the held q and v, in one call: checked first, written only if
 * every value is finite and within the bound, so a refused message changes nothing.
 *
 * In Python the same merge takes a dozen calls (length and value checks, pickers, numpy index
 * assignments, cos and sin of continuous joints); at 1 kHz, with the caches cold between
 * messages, those calls cost more than the kinematics.
 */

#include "_buffers.h"
#include <math.h>
#include <string.h>

#define STACK_VALUES 256

enum { MERGED = 0, REFUSED_VALUES = 1, ZERO_QUATERNION = 2, NON_UNIT_QUATERNION = 3 };

/* Read a sequence of numbers into out (count items); -1 with an error set if one is not a
 * number. */
static int read_numbers(PyObject *sequence, double *out, Py_ssize_t count)
{
    PyObject **items = PySequence_Fast_ITEMS(sequence);
    for (Py_ssize_t i = 0; i < count; ++i) {
        PyObject *item = items[i];
        out[i] = PyFloat_CheckExact(item) ? PyFloat_AS_DOUBLE(item) : PyFloat_AsDouble(item);
        if (out[i] == -1.0 && PyErr_Occurred()) {
            return -1;
        }
    }
    return 0;
}

/* A message's array of numbers: a float64 buffer (a memoryview of the message's bytes, read
 * with memcpy: CDR leaves doubles unaligned in memory), or any sequence of numbers. */
typedef struct {
    PyObject *sequence;
    Py_buffer view;
    int is_view;
    Py_ssize_t count;
} Numbers;

static int take_numbers(PyObject *object, Numbers *numbers, const char *what)
{
    numbers->sequence = NULL;
    numbers->is_view = 0;
    if (PyMemoryView_Check(object)) {
        if (PyObject_GetBuffer(object, &numbers->view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
            return -1;
        }
        if (numbers->view.itemsize != 8 || numbers->view.format == NULL
            || strcmp(numbers->view.format, "d") != 0) {
            PyErr_Format(PyExc_TypeError, "%s: a memoryview of float64 ('d') needed", what);
            PyBuffer_Release(&numbers->view);
            return -1;
        }
        numbers->is_view = 1;
        numbers->count = numbers->view.len / 8;
        return 0;
    }
    if ((numbers->sequence = PySequence_Fast(object, what)) == NULL) {
        return -1;
    }
    numbers->count = PySequence_Fast_GET_SIZE(numbers->sequence);
    return 0;
}

static int copy_numbers(const Numbers *numbers, double *out)
{
    if (numbers->is_view) {
        memcpy(out, numbers->view.buf, (size_t)numbers->count * sizeof(double));
        return 0;
    }
    return read_numbers(numbers->sequence, out, numbers->count);
}

static void release_numbers(Numbers *numbers)
{
    if (numbers->is_view) {
        PyBuffer_Release(&numbers->view);
    }
    Py_XDECREF(numbers->sequence);
}

static int within(const double *values, Py_ssize_t count, double limit)
{
    for (Py_ssize_t i = 0; i < count; ++i) {
        if (!(fabs(values[i]) <= limit)) { /* false for NaN too */
            return 0;
        }
    }
    return 1;
}

/* The index maps of one name list: message position -> q or v index, pairwise. */
typedef struct {
    Py_buffer scalar_from, scalar_to, cos_from, cos_to, v_from, v_to;
    int taken;
} Maps;

static void release_maps(Maps *maps)
{
    Py_buffer *views[] = {&maps->scalar_from, &maps->scalar_to, &maps->cos_from,
                          &maps->cos_to, &maps->v_from, &maps->v_to};
    for (int i = 0; i < maps->taken; ++i) {
        PyBuffer_Release(views[i]);
    }
}

static int take_maps(PyObject *const *args, Maps *maps)
{
    Py_buffer *views[] = {&maps->scalar_from, &maps->scalar_to, &maps->cos_from,
                          &maps->cos_to, &maps->v_from, &maps->v_to};
    maps->taken = 0;
    for (int i = 0; i < 6; ++i) {
        if (get_buffer(args[i], views[i], sizeof(Py_ssize_t), 0, "index map") < 0) {
            release_maps(maps);
            return -1;
        }
        maps->taken = i + 1;
    }
    if (maps->scalar_from.len != maps->scalar_to.len || maps->cos_from.len != maps->cos_to.len
        || maps->v_from.len != maps->v_to.len) {
        PyErr_SetString(PyExc_ValueError, "index maps come in pairs of equal length");
        release_maps(maps);
        return -1;
    }
    return 0;
}

static Py_ssize_t items(const Py_buffer *view)
{
    return view->len / (Py_ssize_t)sizeof(Py_ssize_t);
}

/* Check the indices a merge uses against the sizes they read and write; -1 with an error. */
static int check_map(const Py_buffer *from, const Py_buffer *to, Py_ssize_t count,
                     Py_ssize_t size)
{
    const Py_ssize_t *source = from->buf, *target = to->buf;
    for (Py_ssize_t i = 0; i < items(from); ++i) {
        if (source[i] < 0 || source[i] >= count || target[i] < 0 || target[i] >= size) {
            PyErr_SetString(PyExc_IndexError, "index map out of range");
            return -1;
        }
    }
    return 0;
}

static void scatter(const Py_buffer *from_view, const Py_buffer *to_view, const double *values,
                    double *out)
{
    const Py_ssize_t *from = from_view->buf, *to = to_view->buf;
    for (Py_ssize_t i = 0; i < items(from_view); ++i) {
        out[to[i]] = values[from[i]];
    }
}

static void scatter_angles(const Py_buffer *from_view, const Py_buffer *to_view,
                           const double *values, double *q)
{
    const Py_ssize_t *from = from_view->buf, *to = to_view->buf;
    for (Py_ssize_t i = 0; i < items(from_view); ++i) {
        q[to[i]] = cos(values[from[i]]);
        q[to[i] + 1] = sin(values[from[i]]);
    }
}

/* Check both arrays of numbers, then scatter them; the status, or -1 with an error set. */
static int merge(const Numbers *positions, const Numbers *velocities, const Maps *maps,
                 Py_buffer *q, Py_buffer *v, double limit)
{
    const Py_ssize_t n_positions = positions->count;
    const Py_ssize_t n_velocities = velocities->count;
    const Py_ssize_t nq = q->len / (Py_ssize_t)sizeof(double);
    const Py_ssize_t nv = v->len / (Py_ssize_t)sizeof(double);
    double stack[2 * STACK_VALUES];
    double *values = stack;
    int status = MERGED;

    if ((n_positions
         && (check_map(&maps->scalar_from, &maps->scalar_to, n_positions, nq) < 0
             || check_map(&maps->cos_from, &maps->cos_to, n_positions, nq - 1) < 0))
        || (n_velocities && check_map(&maps->v_from, &maps->v_to, n_velocities, nv) < 0)) {
        return -1;
    }
    if (n_positions + n_velocities > 2 * STACK_VALUES
        && (values = PyMem_Malloc((n_positions + n_velocities) * sizeof(double))) == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    double *position_values = values, *velocity_values = values + n_positions;
    if (copy_numbers(positions, position_values) < 0
        || copy_numbers(velocities, velocity_values) < 0) {
        status = -1;
    } else if (!within(values, n_positions + n_velocities, limit)) {
        status = REFUSED_VALUES;
    } else {
        if (n_positions) {
            scatter(&maps->scalar_from, &maps->scalar_to, position_values, q->buf);
            scatter_angles(&maps->cos_from, &maps->cos_to, position_values, q->buf);
        }
        if (n_velocities) {
            scatter(&maps->v_from, &maps->v_to, velocity_values, v->buf);
        }
    }
    if (values != stack) {
        PyMem_Free(values);
    }
    return status;
}

static PyObject *joints(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer q, v;
    Maps maps;
    Numbers positions, velocities;
    int status = -1;

    (void)module;
    if (nargs != 11) {
        PyErr_SetString(PyExc_TypeError,
                        "joints(positions, velocities, scalar_from, scalar_to, cos_from, cos_to, "
                        "v_from, v_to, q, v, limit) takes 11 arguments");
        return NULL;
    }
    double limit = PyFloat_AsDouble(args[10]);
    if (limit == -1.0 && PyErr_Occurred()) {
        return NULL;
    }
    if (take_numbers(args[0], &positions, "positions: a sequence") < 0) {
        return NULL;
    }
    if (take_numbers(args[1], &velocities, "velocities: a sequence") < 0) {
        release_numbers(&positions);
        return NULL;
    }
    if (take_maps(args + 2, &maps) == 0) {
        if (get_buffer(args[8], &q, sizeof(double), 1, "q") == 0) {
            if (get_buffer(args[9], &v, sizeof(double), 1, "v") == 0) {
                status = merge(&positions, &velocities, &maps, &q, &v, limit);
                PyBuffer_Release(&v);
            }
            PyBuffer_Release(&q);
        }
        release_maps(&maps);
    }
    release_numbers(&velocities);
    release_numbers(&positions);
    return status < 0 ? NULL : PyLong_FromLong(status);
}

/* The root's q[0:7] (position, unit quaternion) and v[0:6] from 13 numbers, checked first. */
static int merge_root(const double *values, double *q, double *v, double limit,
                      double zero_norm, double tolerance)
{
    if (!within(values, 13, limit)) {
        return REFUSED_VALUES;
    }
    double norm = sqrt(values[3] * values[3] + values[4] * values[4] + values[5] * values[5]
                       + values[6] * values[6]);
    if (norm < zero_norm) {
        return ZERO_QUATERNION;
    }
    if (!(fabs(norm - 1.0) < tolerance)) {
        return NON_UNIT_QUATERNION;
    }
    for (int i = 0; i < 3; ++i) {
        q[i] = values[i];
    }
    for (int i = 3; i < 7; ++i) {
        q[i] = values[i] / norm;
    }
    for (int i = 0; i < 6; ++i) {
        v[i] = values[7 + i];
    }
    return MERGED;
}

static PyObject *root(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    double values[13], limit, zero_norm, tolerance;
    Py_buffer q, v;
    Numbers numbers;
    int status;

    (void)module;
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError,
                        "root(values, q, v, limit, zero_norm, tolerance) takes 6 arguments");
        return NULL;
    }
    if (take_numbers(args[0], &numbers, "values: a sequence of numbers") < 0) {
        return NULL;
    }
    if (numbers.count != 13) {
        release_numbers(&numbers);
        PyErr_SetString(PyExc_ValueError, "base pose needs 3 + 4 values and twist 3 + 3");
        return NULL;
    }
    status = copy_numbers(&numbers, values);
    release_numbers(&numbers);
    if (status < 0) {
        return NULL;
    }
    limit = PyFloat_AsDouble(args[3]);
    zero_norm = PyFloat_AsDouble(args[4]);
    tolerance = PyFloat_AsDouble(args[5]);
    if (PyErr_Occurred()) {
        return NULL;
    }
    if (get_buffer(args[1], &q, sizeof(double), 1, "q") < 0) {
        return NULL;
    }
    if (get_buffer(args[2], &v, sizeof(double), 1, "v") < 0) {
        PyBuffer_Release(&q);
        return NULL;
    }
    if (q.len < 7 * (Py_ssize_t)sizeof(double) || v.len < 6 * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "q needs 7 values and v 6 for a floating base");
        status = -1;
    } else {
        status = merge_root(values, q.buf, v.buf, limit, zero_norm, tolerance);
    }
    PyBuffer_Release(&v);
    PyBuffer_Release(&q);
    return status < 0 ? NULL : PyLong_FromLong(status);
}

static PyMethodDef methods[] = {
    {"joints", (PyCFunction)(void (*)(void))joints, METH_FASTCALL,
     "joints(positions, velocities, scalar_from, scalar_to, cos_from, cos_to, v_from, v_to, q, "
     "v, limit) -> status\n\n"
     "Write q[scalar_to] = positions[scalar_from], q[cos_to], q[cos_to + 1] = cos, sin of\n"
     "positions[cos_from] and v[v_to] = velocities[v_from] (sequences or float64 memoryviews;\n"
     "either may be empty: absent)\n"
     "if every value is finite with |value| <= limit: 0; else write nothing and return 1."},
    {"root", (PyCFunction)(void (*)(void))root, METH_FASTCALL,
     "root(values, q, v, limit, zero_norm, tolerance) -> status\n\n"
     "From 13 values (position, quaternion, linear, angular; a sequence or a float64\n"
     "memoryview) write q[0:7] (quaternion normalized) and v[0:6]: 0; or write nothing and\n"
     "return 1 (a value\n"
     "not finite or beyond limit), 2 (quaternion norm below zero_norm), 3 (norm off 1 by\n"
     "tolerance or more)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_merge",
    "Input values merged into the held q and v, checked first, in one call.", -1, methods,
};

PyMODINIT_FUNC PyInit__merge(void)
{
    return PyModule_Create(&module);
}
