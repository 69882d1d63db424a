/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * World poses [x y z qx qy qz qw] of selected frames, in one call, from a table of placements.
 *
 * Per-frame or per-step Python calls cost a microsecond each, more than the kinematics; this
 * loop does in one call what would otherwise take a dozen numpy calls per update.
 */

#include "_buffers.h"
#include <math.h>

#define PLACEMENT_DOUBLES 12 /* rotation (3 x 3, column-major), then translation */
#define POSE_DOUBLES 7

/* Write the unit quaternion [x y z w] (w >= 0) of the column-major rotation r into q.
 * Shepperd's method: the largest of 4w^2, 4x^2, 4y^2, 4z^2 picks the component to divide by,
 * so no division is by a small number. */
static void rotation_to_quaternion(const double *r, double *q)
{
    const double r00 = r[0], r10 = r[1], r20 = r[2];
    const double r01 = r[3], r11 = r[4], r21 = r[5];
    const double r02 = r[6], r12 = r[7], r22 = r[8];
    const double trace = r00 + r11 + r22;
    double x, y, z, w, s;

    if (trace >= r00 && trace >= r11 && trace >= r22) {
        s = 2.0 * sqrt(1.0 + trace);
        w = 0.25 * s;
        x = (r21 - r12) / s;
        y = (r02 - r20) / s;
        z = (r10 - r01) / s;
    } else if (r00 >= r11 && r00 >= r22) {
        s = 2.0 * sqrt(1.0 + r00 - r11 - r22);
        x = 0.25 * s;
        y = (r01 + r10) / s;
        z = (r02 + r20) / s;
        w = (r21 - r12) / s;
    } else if (r11 >= r22) {
        s = 2.0 * sqrt(1.0 - r00 + r11 - r22);
        y = 0.25 * s;
        x = (r01 + r10) / s;
        z = (r12 + r21) / s;
        w = (r02 - r20) / s;
    } else {
        s = 2.0 * sqrt(1.0 - r00 - r11 + r22);
        z = 0.25 * s;
        x = (r02 + r20) / s;
        y = (r12 + r21) / s;
        w = (r10 - r01) / s;
    }
    s = w < 0.0 ? -1.0 : 1.0;
    q[0] = s * x;
    q[1] = s * y;
    q[2] = s * z;
    q[3] = s * w;
}

/* Check the sizes and ids, then convert every selected placement. */
static int convert(const Py_buffer *table, const Py_buffer *ids, const Py_buffer *out)
{
    const double *placements = table->buf;
    const Py_ssize_t *frame_ids = ids->buf;
    double *poses = out->buf;
    const Py_ssize_t rows = table->len / (Py_ssize_t)(PLACEMENT_DOUBLES * sizeof(double));
    const Py_ssize_t count = ids->len / (Py_ssize_t)sizeof(Py_ssize_t);

    if (table->len % (Py_ssize_t)(PLACEMENT_DOUBLES * sizeof(double)) != 0) {
        PyErr_SetString(PyExc_ValueError, "table: rows of 12 float64s needed");
        return -1;
    }
    if (out->len != count * (Py_ssize_t)(POSE_DOUBLES * sizeof(double))) {
        PyErr_Format(PyExc_ValueError, "out: %zd x 7 float64s needed", count);
        return -1;
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        if (frame_ids[i] < 0 || frame_ids[i] >= rows) {
            PyErr_Format(PyExc_IndexError, "frame id %zd not in a table of %zd", frame_ids[i],
                         rows);
            return -1;
        }
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        const double *placement = placements + PLACEMENT_DOUBLES * frame_ids[i];
        double *pose = poses + POSE_DOUBLES * i;
        pose[0] = placement[9];
        pose[1] = placement[10];
        pose[2] = placement[11];
        rotation_to_quaternion(placement, pose + 3);
    }
    return 0;
}

static PyObject *to_poses(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer table, ids, out;
    int status;

    (void)module;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "to_poses(table, ids, out) takes 3 arguments");
        return NULL;
    }
    if (get_buffer(args[0], &table, sizeof(double), 0, "table") < 0) {
        return NULL;
    }
    if (get_buffer(args[1], &ids, sizeof(Py_ssize_t), 0, "ids") < 0) {
        PyBuffer_Release(&table);
        return NULL;
    }
    if (get_buffer(args[2], &out, sizeof(double), 1, "out") < 0) {
        PyBuffer_Release(&ids);
        PyBuffer_Release(&table);
        return NULL;
    }
    status = convert(&table, &ids, &out);
    PyBuffer_Release(&out);
    PyBuffer_Release(&ids);
    PyBuffer_Release(&table);
    if (status < 0) {
        return NULL;
    }
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"to_poses", (PyCFunction)(void (*)(void))to_poses, METH_FASTCALL,
     "to_poses(table, ids, out): write [x y z qx qy qz qw] (qw >= 0) of table[ids] into out.\n\n"
     "table: C-contiguous float64 rows [R column-major, t]; ids: intp; out: (len(ids), 7)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_placements",
    "World poses of many frames from a table of placements, in one call.", -1, methods,
};

PyMODINIT_FUNC PyInit__placements(void)
{
    return PyModule_Create(&module);
}
