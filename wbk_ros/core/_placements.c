/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * World poses [x y z qx qy qz qw] and twists of selected frames, and the centre of mass, in one
 * call each, from tables of Pinocchio's joint placements and joint velocities; and poses of
 * frames relative to each other, written into a message's bytes.
 *
 * Per-frame or per-step Python calls cost a microsecond each, more than the kinematics; these
 * loops do in one call what would otherwise take a dozen numpy calls per update, and read
 * only the frames and joints they need.
 */

#include "_buffers.h"
#include <math.h>
#include <string.h>

#define PLACEMENT_DOUBLES 12 /* rotation (3 x 3, column-major), then translation */
#define POSE_DOUBLES 7
#define MOTION_DOUBLES 6 /* linear, then angular */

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

/* out = a * b for placements [R column-major, t]: R = Ra Rb, t = Ra tb + ta. */
static void compose(const double *restrict a, const double *restrict b, double *restrict out)
{
    for (int c = 0; c < 4; ++c) {
        const double b0 = b[3 * c], b1 = b[3 * c + 1], b2 = b[3 * c + 2];
        out[3 * c] = a[0] * b0 + a[3] * b1 + a[6] * b2;
        out[3 * c + 1] = a[1] * b0 + a[4] * b1 + a[7] * b2;
        out[3 * c + 2] = a[2] * b0 + a[5] * b1 + a[8] * b2;
    }
    out[9] += a[9];
    out[10] += a[10];
    out[11] += a[11];
}

/* Tell whether a placement is, bit for bit, the identity (a link frame on its joint's origin;
 * a -0.0 is composed as any other placement). */
static int is_identity(const double *m)
{
    static const double identity[PLACEMENT_DOUBLES] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    return memcmp(m, identity, sizeof identity) == 0;
}

/* Check that `rows` of `doubles` float64s fill `view` exactly; set an error otherwise. */
static int check_rows(const Py_buffer *view, Py_ssize_t rows, Py_ssize_t doubles,
                      const char *what)
{
    if (view->len != rows * doubles * (Py_ssize_t)sizeof(double)) {
        PyErr_Format(PyExc_ValueError, "%s: %zd x %zd float64s needed", what, rows, doubles);
        return -1;
    }
    return 0;
}

/* Check a joint table, the frames on it (parent joint ids, placements in them) and `out`, of
 * `out_doubles` per frame; return how many frames, or -1 with an error set. */
static Py_ssize_t check_frames(const Py_buffer *joints, const Py_buffer *parents,
                               const Py_buffer *local, const Py_buffer *out,
                               Py_ssize_t out_doubles)
{
    const Py_ssize_t count = parents->len / (Py_ssize_t)sizeof(Py_ssize_t);
    const Py_ssize_t rows = joints->len / (Py_ssize_t)(PLACEMENT_DOUBLES * sizeof(double));
    const Py_ssize_t *parent_ids = parents->buf;

    if (check_rows(joints, rows, PLACEMENT_DOUBLES, "joints") < 0
        || check_rows(local, count, PLACEMENT_DOUBLES, "local") < 0
        || check_rows(out, count, out_doubles, "out") < 0) {
        return -1;
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        if (parent_ids[i] < 0 || parent_ids[i] >= rows) {
            PyErr_Format(PyExc_IndexError, "joint id %zd not in a table of %zd", parent_ids[i],
                         rows);
            return -1;
        }
    }
    return count;
}

/* Check the buffers, then write each frame's world pose. */
static int write_poses(const Py_buffer *joints, const Py_buffer *parents,
                       const Py_buffer *local, const Py_buffer *out)
{
    const Py_ssize_t count = check_frames(joints, parents, local, out, POSE_DOUBLES);
    const Py_ssize_t *parent_ids = parents->buf;
    double placement[PLACEMENT_DOUBLES];

    if (count < 0) {
        return -1;
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        double *pose = (double *)out->buf + POSE_DOUBLES * i;
        const double *joint = (const double *)joints->buf + PLACEMENT_DOUBLES * parent_ids[i];
        const double *frame = (const double *)local->buf + PLACEMENT_DOUBLES * i;
        const double *world = joint;
        if (!is_identity(frame)) {
            compose(joint, frame, placement);
            world = placement;
        }
        pose[0] = world[9];
        pose[1] = world[10];
        pose[2] = world[11];
        rotation_to_quaternion(world, pose + 3);
    }
    return 0;
}

static PyObject *compose_poses(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer views[4];
    static const char *const names[4] = {"joints", "parents", "local", "out"};
    static const Py_ssize_t sizes[4] = {sizeof(double), sizeof(Py_ssize_t), sizeof(double),
                                        sizeof(double)};
    int status;

    (void)module;
    if (nargs != 4) {
        PyErr_SetString(PyExc_TypeError,
                        "compose_poses(joints, parents, local, out) takes 4 arguments");
        return NULL;
    }
    if (get_buffers(args, 4, views, sizes, names, 3, NULL) < 0) {
        return NULL;
    }
    status = write_poses(&views[0], &views[1], &views[2], &views[3]);
    release_buffers(views, 4);
    if (status < 0) {
        return NULL;
    }
    Py_RETURN_NONE;
}

enum { WORLD = 0, LOCAL = 1, LOCAL_WORLD_ALIGNED = 2 }; /* pinocchio.ReferenceFrame */

/* out = R x (transpose: R^T x) for a column-major rotation R. */
static void rotate(const double *r, const double *x, int transpose, double *out)
{
    for (int i = 0; i < 3; ++i) {
        out[i] = transpose ? r[3 * i] * x[0] + r[3 * i + 1] * x[1] + r[3 * i + 2] * x[2]
                           : r[i] * x[0] + r[3 + i] * x[1] + r[6 + i] * x[2];
    }
}

/* Write each frame's twist [linear, angular] in `frame`, as pinocchio.getFrameVelocity does. */
static int write_twists(const Py_buffer *joints, const Py_buffer *velocities,
                        const Py_buffer *parents, const Py_buffer *local, int frame,
                        const Py_buffer *out)
{
    const Py_ssize_t count = check_frames(joints, parents, local, out, MOTION_DOUBLES);
    const Py_ssize_t rows = joints->len / (Py_ssize_t)(PLACEMENT_DOUBLES * sizeof(double));
    const Py_ssize_t *parent_ids = parents->buf;

    if (count < 0 || check_rows(velocities, rows, MOTION_DOUBLES, "velocities") < 0) {
        return -1;
    }
    if (frame != WORLD && frame != LOCAL && frame != LOCAL_WORLD_ALIGNED) {
        PyErr_Format(PyExc_ValueError, "frame: %d is no pinocchio.ReferenceFrame", frame);
        return -1;
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        const double *m = (const double *)joints->buf + PLACEMENT_DOUBLES * parent_ids[i];
        const double *v = (const double *)velocities->buf + MOTION_DOUBLES * parent_ids[i];
        const double *w = v + 3, *placement = (const double *)local->buf + PLACEMENT_DOUBLES * i;
        const double *p = placement + 9;
        double *twist = (double *)out->buf + MOTION_DOUBLES * i;
        const double at_frame[3] = {v[0] + w[1] * p[2] - w[2] * p[1],
                                    v[1] + w[2] * p[0] - w[0] * p[2],
                                    v[2] + w[0] * p[1] - w[1] * p[0]};
        if (frame == LOCAL) {
            rotate(placement, at_frame, 1, twist);
            rotate(placement, w, 1, twist + 3);
        } else if (frame == LOCAL_WORLD_ALIGNED) {
            rotate(m, at_frame, 0, twist);
            rotate(m, w, 0, twist + 3);
        } else {
            const double *t = m + 9, *ow = twist + 3;
            rotate(m, w, 0, twist + 3);
            rotate(m, v, 0, twist);
            twist[0] += t[1] * ow[2] - t[2] * ow[1];
            twist[1] += t[2] * ow[0] - t[0] * ow[2];
            twist[2] += t[0] * ow[1] - t[1] * ow[0];
        }
    }
    return 0;
}

static PyObject *frame_twists(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer views[5];
    static const char *const names[5] = {"joints", "velocities", "parents", "local", "out"};
    static const Py_ssize_t sizes[5] = {sizeof(double), sizeof(double), sizeof(Py_ssize_t),
                                        sizeof(double), sizeof(double)};
    int status, frame;

    (void)module;
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "frame_twists(joints, velocities, parents, local, "
                                         "out, frame) takes 6 arguments");
        return NULL;
    }
    frame = (int)PyLong_AsLong(args[5]);
    if (frame == -1 && PyErr_Occurred()) {
        return NULL;
    }
    if (get_buffers(args, 5, views, sizes, names, 4, NULL) < 0) {
        return NULL;
    }
    status = write_twists(&views[0], &views[1], &views[2], &views[3], frame, &views[4]);
    release_buffers(views, 5);
    if (status < 0) {
        return NULL;
    }
    Py_RETURN_NONE;
}

/* Sum each joint's mass, first moment and its rate in the world frame; divide by the mass. */
static int sum_com(const Py_buffer *joints, const Py_buffer *velocities,
                   const Py_buffer *masses, const Py_buffer *levers, const Py_buffer *out)
{
    const Py_ssize_t count = masses->len / (Py_ssize_t)sizeof(double);
    const double *mass = masses->buf, *lever = levers->buf;
    double *com = out->buf, total = 0.0;

    if (check_rows(joints, count, PLACEMENT_DOUBLES, "joints") < 0
        || (velocities != NULL && check_rows(velocities, count, MOTION_DOUBLES,
                                             "velocities") < 0)
        || check_rows(levers, count, 3, "levers") < 0 || check_rows(out, 2, 3, "out") < 0) {
        return -1;
    }
    for (int r = 0; r < 6; ++r) {
        com[r] = 0.0;
    }
    for (Py_ssize_t i = 1; i < count; ++i) {
        const double *m = (const double *)joints->buf + PLACEMENT_DOUBLES * i;
        const double *c = lever + 3 * i;
        total += mass[i];
        for (int r = 0; r < 3; ++r) {
            com[r] += mass[i] * (m[r] * c[0] + m[3 + r] * c[1] + m[6 + r] * c[2] + m[9 + r]);
        }
        if (velocities != NULL) {
            const double *v = (const double *)velocities->buf + MOTION_DOUBLES * i;
            const double *w = v + 3;
            const double local[3] = {
                mass[i] * (w[1] * c[2] - w[2] * c[1] + v[0]),
                mass[i] * (w[2] * c[0] - w[0] * c[2] + v[1]),
                mass[i] * (w[0] * c[1] - w[1] * c[0] + v[2]),
            };
            for (int r = 0; r < 3; ++r) {
                com[3 + r] += m[r] * local[0] + m[3 + r] * local[1] + m[6 + r] * local[2];
            }
        }
    }
    for (int r = 0; r < 6; ++r) {
        com[r] /= total;
    }
    return 0;
}

static PyObject *center_of_mass(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer views[5];
    static const char *const names[5] = {"joints", "velocities", "masses", "levers", "out"};
    static const Py_ssize_t sizes[5] = {sizeof(double), sizeof(double), sizeof(double),
                                        sizeof(double), sizeof(double)};
    static const int nullable[5] = {0, 1, 0, 0, 0};
    int status;

    (void)module;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "center_of_mass(joints, velocities, masses, levers, "
                                         "out) takes 5 arguments");
        return NULL;
    }
    if (get_buffers(args, 5, views, sizes, names, 4, nullable) < 0) {
        return NULL;
    }
    status = sum_com(&views[0], views[1].obj != NULL ? &views[1] : NULL, &views[2], &views[3],
                     &views[4]);
    release_buffers(views, 5);
    if (status < 0) {
        return NULL;
    }
    Py_RETURN_NONE;
}

/* out = parent^-1 * child for poses [x y z qx qy qz qw]: R_p^T (t_c - t_p), conj(q_p) q_c. */
static void relative_pose(const double *parent, const double *child, double *out)
{
    const double ux = -parent[3], uy = -parent[4], uz = -parent[5], w = parent[6];
    const double dx = child[0] - parent[0], dy = child[1] - parent[1], dz = child[2] - parent[2];
    const double tx = 2.0 * (uy * dz - uz * dy), ty = 2.0 * (uz * dx - ux * dz),
                 tz = 2.0 * (ux * dy - uy * dx);
    const double bx = child[3], by = child[4], bz = child[5], bw = child[6];
    out[0] = dx + w * tx + uy * tz - uz * ty;
    out[1] = dy + w * ty + uz * tx - ux * tz;
    out[2] = dz + w * tz + ux * ty - uy * tx;
    out[3] = w * bx + bw * ux + uy * bz - uz * by;
    out[4] = w * by + bw * uy + uz * bx - ux * bz;
    out[5] = w * bz + bw * uz + ux * by - uy * bx;
    out[6] = w * bw - ux * bx - uy * by - uz * bz;
}

/* Check rows and offsets, then write each child's pose in its parent's at its byte offset. */
static int write_relative(const Py_buffer *poses, const Py_buffer *parents,
                          const Py_buffer *children, const Py_buffer *offsets,
                          const Py_buffer *out)
{
    const Py_ssize_t count = parents->len / (Py_ssize_t)sizeof(Py_ssize_t);
    const Py_ssize_t rows = poses->len / (Py_ssize_t)(POSE_DOUBLES * sizeof(double));
    const Py_ssize_t *parent_rows = parents->buf, *child_rows = children->buf;
    const Py_ssize_t *at = offsets->buf;
    const Py_ssize_t pose_bytes = POSE_DOUBLES * (Py_ssize_t)sizeof(double);
    double pose[POSE_DOUBLES];

    if (poses->len % pose_bytes != 0 || children->len != parents->len
        || offsets->len != parents->len) {
        PyErr_SetString(PyExc_ValueError,
                        "poses: rows of 7 float64s; parents, children, offsets: one each");
        return -1;
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        if (parent_rows[i] < 0 || parent_rows[i] >= rows || child_rows[i] < 0
            || child_rows[i] >= rows) {
            PyErr_Format(PyExc_IndexError, "pose row not in a table of %zd", rows);
            return -1;
        }
        if (at[i] < 0 || at[i] > out->len - pose_bytes) {
            PyErr_Format(PyExc_IndexError, "offset %zd not in a buffer of %zd bytes", at[i],
                         out->len);
            return -1;
        }
    }
    for (Py_ssize_t i = 0; i < count; ++i) {
        relative_pose((const double *)poses->buf + POSE_DOUBLES * parent_rows[i],
                      (const double *)poses->buf + POSE_DOUBLES * child_rows[i], pose);
        memcpy((char *)out->buf + at[i], pose, sizeof pose);
    }
    return 0;
}

static PyObject *relative_poses(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer views[5];
    static const char *const names[5] = {"poses", "parents", "children", "offsets", "out"};
    static const Py_ssize_t sizes[5] = {sizeof(double), sizeof(Py_ssize_t), sizeof(Py_ssize_t),
                                        sizeof(Py_ssize_t), 1};
    int status;

    (void)module;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError,
                        "relative_poses(poses, parents, children, offsets, out) takes 5 arguments");
        return NULL;
    }
    if (get_buffers(args, 5, views, sizes, names, 4, NULL) < 0) {
        return NULL;
    }
    status = write_relative(&views[0], &views[1], &views[2], &views[3], &views[4]);
    release_buffers(views, 5);
    if (status < 0) {
        return NULL;
    }
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"compose_poses", (PyCFunction)(void (*)(void))compose_poses, METH_FASTCALL,
     "compose_poses(joints, parents, local, out): out[i] = pose of joints[parents[i]] * local[i].\n\n"
     "joints, local: float64 rows [R column-major, t]; parents: intp; out: (len(parents), 7)."},
    {"frame_twists", (PyCFunction)(void (*)(void))frame_twists, METH_FASTCALL,
     "frame_twists(joints, velocities, parents, local, out, frame): frames' twists.\n\n"
     "out[i] = [linear, angular] of the frame local[i] on joint parents[i] in `frame`\n"
     "(int(pinocchio.ReferenceFrame)), as pinocchio.getFrameVelocity gives it; joints and\n"
     "velocities are the tables of every joint's world placement and twist in its frame."},
    {"relative_poses", (PyCFunction)(void (*)(void))relative_poses, METH_FASTCALL,
     "relative_poses(poses, parents, children, offsets, out): child in parent, into bytes.\n\n"
     "For each i, poses[parents[i]]^-1 * poses[children[i]] as [x y z qx qy qz qw] float64s\n"
     "at byte offsets[i] of the writable buffer out; poses rows [x y z qx qy qz qw]."},
    {"center_of_mass", (PyCFunction)(void (*)(void))center_of_mass, METH_FASTCALL,
     "center_of_mass(joints, velocities, masses, levers, out): CoM and its velocity.\n\n"
     "Joints 1.. of the tables (0 is the universe): joints rows [R, t] (world placements),\n"
     "velocities rows [linear, angular] in each joint's frame (None: no velocity), masses,\n"
     "levers (n, 3) in each joint's frame; out (2, 3): the world CoM and its velocity."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_placements",
    "World poses and twists of many frames, and the CoM, from tables of placements.", -1, methods,
};

PyMODINIT_FUNC PyInit__placements(void)
{
    return PyModule_Create(&module);
}
