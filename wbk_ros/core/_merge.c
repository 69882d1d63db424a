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
#include <stdint.h>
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

/* A JointState laid out as a known one: where its parts lie (byte offsets and the count of
 * each array), as the reader found them in the last message of its name list. */
enum { SIZE, NAMES_AT, POSITIONS_COUNT_AT, VELOCITIES_COUNT_AT, COUNT, POSITIONS_AT,
       VELOCITIES_AT, LAYOUT_FIELDS };

#define STAMP_AT 4
#define FRAME_ID_AT 12

static uint32_t uint32_at(const unsigned char *bytes, Py_ssize_t at)
{
    uint32_t value;
    memcpy(&value, bytes + at, sizeof value);
    return value;
}

/* The name list of a known layout: its bytes as they last came, a mask that is 0 at its
 * alignment padding (publishers leave those bytes unset) and its bytes with the padding 0. */
typedef struct {
    const unsigned char *raw, *mask, *known;
    Py_ssize_t size;
} NameBytes;

static int read_names(PyObject *tuple, NameBytes *names)
{
    PyObject *parts[3];
    if (!PyTuple_CheckExact(tuple) || PyTuple_GET_SIZE(tuple) != 3) {
        PyErr_SetString(PyExc_TypeError, "names: a tuple (raw, mask, known) of bytes");
        return -1;
    }
    for (Py_ssize_t i = 0; i < 3; ++i) {
        parts[i] = PyTuple_GET_ITEM(tuple, i);
        if (!PyBytes_CheckExact(parts[i])
            || PyBytes_GET_SIZE(parts[i]) != PyBytes_GET_SIZE(parts[0])) {
            PyErr_SetString(PyExc_TypeError, "names: bytes of one length");
            return -1;
        }
    }
    names->raw = (const unsigned char *)PyBytes_AS_STRING(parts[0]);
    names->mask = (const unsigned char *)PyBytes_AS_STRING(parts[1]);
    names->known = (const unsigned char *)PyBytes_AS_STRING(parts[2]);
    names->size = PyBytes_GET_SIZE(parts[0]);
    return 0;
}

/* Tell whether the name list at `bytes` is the known one, every byte but padding compared. */
static int same_names(const unsigned char *bytes, const NameBytes *names)
{
    if (memcmp(bytes, names->raw, (size_t)names->size) == 0) {
        return 1;
    }
    Py_ssize_t i = 0;
    for (; i + 8 <= names->size; i += 8) {
        uint64_t word, mask, known;
        memcpy(&word, bytes + i, 8);
        memcpy(&mask, names->mask + i, 8);
        memcpy(&known, names->known + i, 8);
        if ((word & mask) != known) {
            return 0;
        }
    }
    for (; i < names->size; ++i) {
        if ((bytes[i] & names->mask[i]) != names->known[i]) {
            return 0;
        }
    }
    return 1;
}

/* Tell whether `bytes` (of the layout's size) hold their parts where the layout has them and
 * the known name list at its place: the same message shape, so the same offsets. */
static int laid_out_as(const unsigned char *bytes, const Py_ssize_t *layout,
                       const NameBytes *names)
{
    const Py_ssize_t size = layout[SIZE], count = layout[COUNT];
    if (size < FRAME_ID_AT + 4 || bytes[0] != 0x00 || bytes[1] != 0x01) {
        return 0;
    }
    const Py_ssize_t frame_end = FRAME_ID_AT + 4 + (Py_ssize_t)uint32_at(bytes, FRAME_ID_AT);
    const Py_ssize_t names_at = frame_end + ((4 - (frame_end - 4) % 4) % 4);
    return (names_at == layout[NAMES_AT] && names_at + names->size <= size
            && layout[POSITIONS_COUNT_AT] + 4 <= size && layout[VELOCITIES_COUNT_AT] + 4 <= size
            && uint32_at(bytes, layout[POSITIONS_COUNT_AT]) == (uint32_t)count
            && uint32_at(bytes, layout[VELOCITIES_COUNT_AT]) == (uint32_t)count
            && layout[POSITIONS_AT] + 8 * count <= size
            && layout[VELOCITIES_AT] + 8 * count <= size
            && same_names(bytes + names_at, names));
}

static int read_layout(PyObject *tuple, Py_ssize_t *layout)
{
    if (!PyTuple_CheckExact(tuple) || PyTuple_GET_SIZE(tuple) != LAYOUT_FIELDS) {
        PyErr_SetString(PyExc_TypeError, "layout: a tuple of 7 offsets and counts");
        return -1;
    }
    for (Py_ssize_t i = 0; i < LAYOUT_FIELDS; ++i) {
        layout[i] = PyLong_AsSsize_t(PyTuple_GET_ITEM(tuple, i));
        if (layout[i] < 0) {
            if (!PyErr_Occurred()) {
                PyErr_SetString(PyExc_ValueError, "layout: offsets and counts are not negative");
            }
            return -1;
        }
    }
    return 0;
}

/* Merge a joint state of the known layout whose stamp is not zero nor before `last_ns`;
 * 1 where it is taken (stamp written), 0 where the caller must read it the long way, or -1. */
static int take_repeat(const Py_buffer *data, const Py_ssize_t *layout, const NameBytes *names,
                       const Maps *maps, Py_buffer *q, Py_buffer *v, double limit,
                       long long last_ns, int32_t *sec, uint32_t *nanosec, long long *stamp_ns)
{
    const unsigned char *bytes = data->buf;
    if (data->len != layout[SIZE] || !laid_out_as(bytes, layout, names)) {
        return 0;
    }
    memcpy(sec, bytes + STAMP_AT, sizeof *sec);
    memcpy(nanosec, bytes + STAMP_AT + 4, sizeof *nanosec);
    *stamp_ns = (long long)*sec * 1000000000LL + (long long)*nanosec;
    if (*stamp_ns == 0 || *stamp_ns < last_ns) {
        return 0;
    }
    Numbers positions = {.is_view = 1, .count = layout[COUNT]};
    Numbers velocities = {.is_view = 1, .count = layout[COUNT]};
    positions.view.buf = (void *)(bytes + layout[POSITIONS_AT]);
    velocities.view.buf = (void *)(bytes + layout[VELOCITIES_AT]);
    const int status = merge(&positions, &velocities, maps, q, v, limit);
    return status < 0 ? -1 : status == MERGED;
}

static PyObject *repeat(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_ssize_t layout[LAYOUT_FIELDS];
    Py_buffer data, q, v;
    Maps maps;
    int32_t sec;
    uint32_t nanosec;
    long long stamp_ns;
    int taken = -1;

    (void)module;
    if (nargs != 13) {
        PyErr_SetString(PyExc_TypeError,
                        "repeat(layout, names, scalar_from, scalar_to, cos_from, cos_to, v_from, "
                        "v_to, q, v, limit, data, last_ns) takes 13 arguments");
        return NULL;
    }
    if (read_layout(args[0], layout) < 0) {
        return NULL;
    }
    NameBytes names;
    if (read_names(args[1], &names) < 0) {
        return NULL;
    }
    const double limit = PyFloat_AsDouble(args[10]);
    const long long last_ns = PyLong_AsLongLong(args[12]);
    if (PyErr_Occurred()) {
        return NULL;
    }
    if (PyObject_GetBuffer(args[11], &data, PyBUF_SIMPLE) < 0) {
        return NULL;
    }
    if (take_maps(args + 2, &maps) == 0) {
        if (get_buffer(args[8], &q, sizeof(double), 1, "q") == 0) {
            if (get_buffer(args[9], &v, sizeof(double), 1, "v") == 0) {
                taken = take_repeat(&data, layout, &names, &maps, &q, &v, limit, last_ns, &sec,
                                    &nanosec, &stamp_ns);
                PyBuffer_Release(&v);
            }
            PyBuffer_Release(&q);
        }
        release_maps(&maps);
    }
    PyBuffer_Release(&data);
    if (taken < 0) {
        return NULL;
    }
    if (!taken) {
        Py_RETURN_NONE;
    }
    return Py_BuildValue("((iI)L)", (int)sec, (unsigned int)nanosec, stamp_ns);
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

/* An Odometry laid out as a known one: its size, where its child_frame_id and its pose start;
 * the frame names' bytes (each length, then text) compared where they lie. */
enum { ODOMETRY_SIZE, CHILD_AT, VALUES_AT, ODOMETRY_FIELDS };

#define COVARIANCE_DOUBLES 36

static int odometry_as(const Py_buffer *data, const Py_ssize_t *layout, PyObject *frame,
                       PyObject *child)
{
    const unsigned char *bytes = data->buf;
    const Py_ssize_t size = layout[ODOMETRY_SIZE];
    const Py_ssize_t frame_size = PyBytes_GET_SIZE(frame), child_size = PyBytes_GET_SIZE(child);
    return (data->len == size && size >= FRAME_ID_AT && bytes[0] == 0x00 && bytes[1] == 0x01
            && FRAME_ID_AT + frame_size <= size && layout[CHILD_AT] + child_size <= size
            && layout[VALUES_AT] + (13 + COVARIANCE_DOUBLES) * 8 <= size
            && memcmp(bytes + FRAME_ID_AT, PyBytes_AS_STRING(frame), (size_t)frame_size) == 0
            && memcmp(bytes + layout[CHILD_AT], PyBytes_AS_STRING(child), (size_t)child_size)
                   == 0);
}

static PyObject *repeat_root(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_ssize_t layout[ODOMETRY_FIELDS];
    double values[13];
    Py_buffer data, q, v;
    int32_t sec;
    uint32_t nanosec;
    int status = -1;

    (void)module;
    if (nargs != 9) {
        PyErr_SetString(PyExc_TypeError, "repeat_root(layout, frame, child, q, v, limit, "
                                         "zero_norm, tolerance, data) takes 9 arguments");
        return NULL;
    }
    if (!PyTuple_CheckExact(args[0]) || PyTuple_GET_SIZE(args[0]) != ODOMETRY_FIELDS
        || !PyBytes_CheckExact(args[1]) || !PyBytes_CheckExact(args[2])) {
        PyErr_SetString(PyExc_TypeError, "layout: (size, child_at, values_at); frames: bytes");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < ODOMETRY_FIELDS; ++i) {
        layout[i] = PyLong_AsSsize_t(PyTuple_GET_ITEM(args[0], i));
        if (layout[i] < 0) {
            if (!PyErr_Occurred()) {
                PyErr_SetString(PyExc_ValueError, "layout: offsets are not negative");
            }
            return NULL;
        }
    }
    const double limit = PyFloat_AsDouble(args[5]);
    const double zero_norm = PyFloat_AsDouble(args[6]);
    const double tolerance = PyFloat_AsDouble(args[7]);
    if (PyErr_Occurred()) {
        return NULL;
    }
    if (PyObject_GetBuffer(args[8], &data, PyBUF_SIMPLE) < 0) {
        return NULL;
    }
    if (get_buffer(args[3], &q, sizeof(double), 1, "q") == 0) {
        if (get_buffer(args[4], &v, sizeof(double), 1, "v") == 0) {
            status = 0;
            if (q.len < 7 * (Py_ssize_t)sizeof(double) || v.len < 6 * (Py_ssize_t)sizeof(double)) {
                PyErr_SetString(PyExc_ValueError, "q needs 7 values and v 6 for a floating base");
                status = -1;
            } else if (odometry_as(&data, layout, args[1], args[2])) {
                const unsigned char *at = (const unsigned char *)data.buf + layout[VALUES_AT];
                memcpy(&sec, (const unsigned char *)data.buf + STAMP_AT, sizeof sec);
                memcpy(&nanosec, (const unsigned char *)data.buf + STAMP_AT + 4, sizeof nanosec);
                memcpy(values, at, 7 * sizeof(double));
                memcpy(values + 7, at + (7 + COVARIANCE_DOUBLES) * 8, 6 * sizeof(double));
                status = (sec != 0 || nanosec != 0)
                         && merge_root(values, q.buf, v.buf, limit, zero_norm, tolerance)
                                == MERGED;
            }
            PyBuffer_Release(&v);
        }
        PyBuffer_Release(&q);
    }
    PyBuffer_Release(&data);
    if (status < 0) {
        return NULL;
    }
    if (!status) {
        Py_RETURN_NONE;
    }
    return PyLong_FromLongLong((long long)sec * 1000000000LL + (long long)nanosec);
}

static PyMethodDef methods[] = {
    {"joints", (PyCFunction)(void (*)(void))joints, METH_FASTCALL,
     "joints(positions, velocities, scalar_from, scalar_to, cos_from, cos_to, v_from, v_to, q, "
     "v, limit) -> status\n\n"
     "Write q[scalar_to] = positions[scalar_from], q[cos_to], q[cos_to + 1] = cos, sin of\n"
     "positions[cos_from] and v[v_to] = velocities[v_from] (sequences or float64 memoryviews;\n"
     "either may be empty: absent)\n"
     "if every value is finite with |value| <= limit: 0; else write nothing and return 1."},
    {"repeat", (PyCFunction)(void (*)(void))repeat, METH_FASTCALL,
     "repeat(layout, names, scalar_from, scalar_to, cos_from, cos_to, v_from, v_to, q, v,\n"
     "limit, data, last_ns) -> ((sec, nanosec), stamp_ns) or None\n\n"
     "Merge a JointState's CDR bytes laid out as the known one: layout = (size, names_at,\n"
     "positions_count_at, velocities_count_at, count, positions_at, velocities_at), `names`\n"
     "(raw, mask, known): the name list at names_at as it last came, 0 at its padding, and\n"
     "masked; positions and velocities `count` each. None, writing\n"
     "nothing, where the bytes are laid out otherwise, the stamp is zero or before last_ns,\n"
     "or a value is refused (see joints): the message is for the long way."},
    {"repeat_root", (PyCFunction)(void (*)(void))repeat_root, METH_FASTCALL,
     "repeat_root(layout, frame, child, q, v, limit, zero_norm, tolerance, data) -> stamp_ns\n"
     "or None\n\n"
     "Do root() with an Odometry's CDR bytes laid out as the known one: layout = (size,\n"
     "child_at, values_at), frame and child the frame names' bytes at the header's frame_id\n"
     "and at child_at. None, writing nothing, where the bytes are laid out otherwise, the\n"
     "stamp is zero or the pose is refused: the message is for the long way."},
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
