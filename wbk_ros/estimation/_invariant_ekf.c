/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * The contact-aided invariant EKF's per-sample numerics, one call each (invariant_ekf.py holds
 * the model and the same steps in numpy): the propagation of mean and covariance over one IMU
 * sample, and the correction by the stance contacts' measured positions.
 *
 * From Python each step is some fifty numpy calls of a microsecond or more; here the
 * transition's sparsity is used too: Phi = I + E with at most 66 + 9 K entries in E, so
 * Phi (P + Q dt) Phi^T costs a few thousand multiplications, not two dense products.
 *
 * The state is one float64 buffer: R (row-major, world <- IMU), v, p, d_1 .. d_K, b_g, b_a;
 * the covariance is n x n, n = 15 + 3 K, in the same order (xi_R, xi_v, xi_p, xi_d.., zeta).
 */

#include "../core/_buffers.h"
#include "../core/_cholesky.h"

#include <math.h>
#include <string.h>

#define MAX_CONTACTS 16
#define MAX_N (15 + 3 * MAX_CONTACTS)
#define MAX_ROWS (3 * MAX_CONTACTS)
#define SMALL_ANGLE 1e-5
#define MAX_ENTRIES (66 + 9 * MAX_CONTACTS)

typedef struct {
    int row, col;
    double value;
} Entry;

static void cross_matrix(const double *w, double *m)
{
    m[0] = 0.0;   m[1] = -w[2]; m[2] = w[1];
    m[3] = w[2];  m[4] = 0.0;   m[5] = -w[0];
    m[6] = -w[1]; m[7] = w[0];  m[8] = 0.0;
}

static void multiply3(const double *a, const double *b, double *out)
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            out[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
        }
    }
}

static void apply3(const double *m, const double *x, double *out)
{
    for (int i = 0; i < 3; ++i) {
        out[i] = m[i * 3] * x[0] + m[i * 3 + 1] * x[1] + m[i * 3 + 2] * x[2];
    }
}

/* a I + b [phi]_x + c [phi]_x^2 */
static void series(const double *phi, double a, double b, double c, double *out)
{
    double k[9], k2[9];
    cross_matrix(phi, k);
    multiply3(k, k, k2);
    for (int i = 0; i < 9; ++i) {
        out[i] = b * k[i] + c * k2[i];
    }
    out[0] += a;
    out[4] += a;
    out[8] += a;
}

/* Gamma_0 (the rotation exp), Gamma_1 (SO(3)'s left Jacobian) and Gamma_2 of phi. */
static void gammas(const double *phi, double *g0, double *g1, double *g2)
{
    const double t2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2], t = sqrt(t2);
    if (t < SMALL_ANGLE) {
        series(phi, 1.0, 1.0, 0.5, g0);
        if (g1 != NULL) {
            series(phi, 1.0, 0.5, 1.0 / 6.0, g1);
        }
        if (g2 != NULL) {
            series(phi, 0.5, 1.0 / 6.0, 1.0 / 24.0, g2);
        }
        return;
    }
    const double s = sin(t), c = cos(t);
    series(phi, 1.0, s / t, (1.0 - c) / t2, g0);
    if (g1 != NULL) {
        series(phi, 1.0, (1.0 - c) / t2, (t - s) / (t2 * t), g1);
    }
    if (g2 != NULL) {
        series(phi, 0.5, (t - s) / (t2 * t), (t2 + 2.0 * c - 2.0) / (2.0 * t2 * t2), g2);
    }
}

static int add_block(Entry *entries, int count, int row, int col, const double *m, double scale)
{
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            entries[count].row = row + i;
            entries[count].col = col + j;
            entries[count++].value = scale * m[i * 3 + j];
        }
    }
    return count;
}

/* The entries of E = Phi - I over dt at the state (Hartley et al. 2020, the bias columns). */
static int transition_entries(const double *x, int contacts, const double *gravity, double dt,
                              Entry *e)
{
    const int n = 15 + 3 * contacts, gyro = n - 6, accel = n - 3;
    const double *r = x, *v = x + 9, *p = x + 12;
    double g[9], gr[9], vx[9], vr[9], px[9], pr[9], dx[9], dr[9], pbias[9], vbias[9];
    int count = 0;

    cross_matrix(gravity, g);
    multiply3(g, r, gr);
    cross_matrix(v, vx);
    multiply3(vx, r, vr);
    cross_matrix(p, px);
    multiply3(px, r, pr);
    count = add_block(e, count, 3, 0, g, dt);
    count = add_block(e, count, 6, 0, g, 0.5 * dt * dt);
    for (int i = 0; i < 3; ++i) {
        e[count].row = 6 + i;
        e[count].col = 3 + i;
        e[count++].value = dt;
    }
    count = add_block(e, count, 0, gyro, r, -dt);
    for (int i = 0; i < 9; ++i) {
        vbias[i] = -vr[i] * dt - 0.5 * dt * dt * gr[i];
        pbias[i] = -pr[i] * dt - 0.5 * dt * dt * vr[i] - dt * dt * dt / 6.0 * gr[i];
    }
    count = add_block(e, count, 3, gyro, vbias, 1.0);
    count = add_block(e, count, 6, gyro, pbias, 1.0);
    for (int k = 0; k < contacts; ++k) {
        cross_matrix(x + 15 + 3 * k, dx);
        multiply3(dx, r, dr);
        count = add_block(e, count, 9 + 3 * k, gyro, dr, -dt);
    }
    count = add_block(e, count, 3, accel, r, -dt);
    count = add_block(e, count, 6, accel, r, -0.5 * dt * dt);
    return count;
}

/* M += dt Q: the gyro's noise through the adjoint ([x]_x for x = v, p, d_k), the others'. */
static void add_noise(double *m, int n, const double *x, int contacts, const double *noise,
                      double dt)
{
    const int blocks = 3 + contacts;
    double spread[(3 + MAX_CONTACTS) * 9];
    const double gyro = noise[0] * noise[0] * dt;
    spread[0] = 1.0; spread[1] = 0.0; spread[2] = 0.0;
    spread[3] = 0.0; spread[4] = 1.0; spread[5] = 0.0;
    spread[6] = 0.0; spread[7] = 0.0; spread[8] = 1.0;
    cross_matrix(x + 9, spread + 9);
    cross_matrix(x + 12, spread + 18);
    for (int k = 0; k < contacts; ++k) {
        cross_matrix(x + 15 + 3 * k, spread + 27 + 9 * k);
    }
    for (int a = 0; a < blocks; ++a) {
        const double *xa = spread + 9 * a;
        for (int b = 0; b < blocks; ++b) {
            const double *xb = spread + 9 * b;
            for (int i = 0; i < 3; ++i) {
                for (int j = 0; j < 3; ++j) {
                    const double dot = xa[i * 3] * xb[j * 3] + xa[i * 3 + 1] * xb[j * 3 + 1]
                                       + xa[i * 3 + 2] * xb[j * 3 + 2];
                    m[(3 * a + i) * n + 3 * b + j] += gyro * dot;
                }
            }
        }
    }
    for (int i = 0; i < 3; ++i) {
        m[(3 + i) * n + 3 + i] += noise[1] * noise[1] * dt;
        for (int k = 0; k < contacts; ++k) {
            const int row = 9 + 3 * k + i;
            m[row * n + row] += noise[4] * noise[4] * dt;
        }
        m[(n - 6 + i) * n + n - 6 + i] += noise[2] * noise[2] * dt;
        m[(n - 3 + i) * n + n - 3 + i] += noise[3] * noise[3] * dt;
    }
}

static int contacts_of(const Py_buffer *state, const Py_buffer *covariance, int *n)
{
    const Py_ssize_t length = state->len / (Py_ssize_t)sizeof(double);
    const int contacts = (int)((length - 21) / 3);
    *n = 15 + 3 * contacts;
    if (length < 21 || (length - 21) % 3 || contacts > MAX_CONTACTS
            || covariance->len != (Py_ssize_t)sizeof(double) * *n * *n) {
        PyErr_SetString(PyExc_ValueError, "state of 21 + 3 K and covariance of n x n float64s, "
                                          "n = 15 + 3 K, K <= 16, needed");
        return -1;
    }
    return contacts;
}

static void symmetrize(double *p, int n)
{
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < i; ++j) {
            const double mean = 0.5 * (p[i * n + j] + p[j * n + i]);
            p[i * n + j] = p[j * n + i] = mean;
        }
    }
}

static void propagate_state(double *x, int contacts, const double *sample, const double *noise,
                            double dt)
{
    const int n = 15 + 3 * contacts;
    double rate[3], force[3], phi[3], g0[9], g1[9], g2[9], a1[3], a2[3], r[9], w1[3], w2[3];
    const double *gravity = noise + 5;
    for (int i = 0; i < 3; ++i) {
        rate[i] = sample[i] - x[n + i];
        force[i] = sample[3 + i] - x[n + 3 + i];
        phi[i] = rate[i] * dt;
    }
    gammas(phi, g0, g1, g2);
    apply3(g1, force, a1);
    apply3(g2, force, a2);
    apply3(x, a1, w1);
    apply3(x, a2, w2);
    for (int i = 0; i < 3; ++i) {
        x[12 + i] += x[9 + i] * dt + w2[i] * dt * dt + 0.5 * gravity[i] * dt * dt;
        x[9 + i] += w1[i] * dt + gravity[i] * dt;
    }
    multiply3(x, g0, r);
    memcpy(x, r, sizeof(r));
}

/* propagate(state, covariance, sample, noise, dt) */
static PyObject *propagate(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    static const Py_ssize_t sizes[4] = {8, 8, 8, 8};
    static const char *const names[4] = {"sample", "noise", "state", "covariance"};
    Py_buffer views[4];
    PyObject *ordered[4];
    Entry entries[MAX_ENTRIES];
    double m[MAX_N * MAX_N], a[MAX_N * MAX_N];
    int n;

    (void)module;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "propagate(state, covariance, sample, noise, dt)");
        return NULL;
    }
    const double dt = PyFloat_AsDouble(args[4]);
    if (dt == -1.0 && PyErr_Occurred()) {
        return NULL;
    }
    ordered[0] = args[2];
    ordered[1] = args[3];
    ordered[2] = args[0];
    ordered[3] = args[1];
    if (get_buffers(ordered, 4, views, sizes, names, 2, NULL) < 0) {
        return NULL;
    }
    const int contacts = contacts_of(&views[2], &views[3], &n);
    if (contacts < 0 || views[0].len != 6 * 8 || views[1].len != 8 * 8) {
        if (contacts >= 0) {
            PyErr_SetString(PyExc_ValueError, "sample of 6 and noise of 8 float64s needed");
        }
        release_buffers(views, 4);
        return NULL;
    }
    double *x = views[2].buf, *p = views[3].buf;
    const double *noise = views[1].buf;
    const int count = transition_entries(x, contacts, noise + 5, dt, entries);
    memcpy(m, p, sizeof(double) * (size_t)(n * n));
    add_noise(m, n, x, contacts, noise, dt);
    memcpy(a, m, sizeof(double) * (size_t)(n * n));
    for (int e = 0; e < count; ++e) {
        const double *from = m + entries[e].col * n;
        double *to = a + entries[e].row * n;
        const double value = entries[e].value;
        for (int j = 0; j < n; ++j) {
            to[j] += value * from[j];
        }
    }
    memcpy(p, a, sizeof(double) * (size_t)(n * n));
    for (int e = 0; e < count; ++e) {
        const int row = entries[e].row, col = entries[e].col;
        const double value = entries[e].value;
        for (int i = 0; i < n; ++i) {
            p[i * n + row] += value * a[i * n + col];
        }
    }
    symmetrize(p, n);
    propagate_state(x, contacts, views[0].buf, noise, dt);
    release_buffers(views, 4);
    Py_RETURN_NONE;
}

/* X <- exp(-xi) X, b <- b - zeta, for the error estimate xi. */
static void undo(double *x, int contacts, const double *error)
{
    const int n = 15 + 3 * contacts;
    double step[3] = {-error[0], -error[1], -error[2]}, turn[9], jac[9], r[9], t[3], j[3];
    gammas(step, turn, jac, NULL);
    multiply3(turn, x, r);
    memcpy(x, r, sizeof(r));
    for (int block = 1; block < 3 + contacts; ++block) {
        double *point = x + 6 + 3 * block;
        apply3(turn, point, t);
        apply3(jac, error + 3 * block, j);
        for (int i = 0; i < 3; ++i) {
            point[i] = t[i] - j[i];
        }
    }
    for (int i = 0; i < 6; ++i) {
        x[n + i] -= error[n - 6 + i];
    }
}

/* correct(state, covariance, measured, noise, slots) -> bool */
static PyObject *correct(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    static const Py_ssize_t sizes[5] = {8, 8, 8, 8, 8};
    static const char *const names[5] = {"measured", "noise", "slots", "state", "covariance"};
    Py_buffer views[5];
    PyObject *ordered[5];
    double ph[MAX_N * MAX_ROWS], gain[MAX_N * MAX_ROWS], s[MAX_ROWS * MAX_ROWS];
    double residual[MAX_ROWS], error[MAX_N], row[MAX_ROWS];
    int n, ok = 0;

    (void)module;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "correct(state, covariance, measured, noise, slots)");
        return NULL;
    }
    ordered[0] = args[2];
    ordered[1] = args[3];
    ordered[2] = args[4];
    ordered[3] = args[0];
    ordered[4] = args[1];
    if (get_buffers(ordered, 5, views, sizes, names, 3, NULL) < 0) {
        return NULL;
    }
    const int contacts = contacts_of(&views[3], &views[4], &n);
    const Py_ssize_t m = views[2].len / 8;
    if (contacts < 0 || m > contacts || views[0].len != 24 * m || views[1].len != 72 * m) {
        if (contacts >= 0) {
            PyErr_SetString(PyExc_ValueError, "measured m x 3, noise m x 3 x 3, slots m int64s");
        }
        release_buffers(views, 5);
        return NULL;
    }
    const int rows = (int)(3 * m);
    double *x = views[3].buf, *p = views[4].buf;
    const double *measured = views[0].buf, *noise = views[1].buf;
    const long long *slots = views[2].buf;
    for (Py_ssize_t i = 0; i < m; ++i) {
        if (slots[i] < 0 || slots[i] >= contacts) {
            PyErr_SetString(PyExc_ValueError, "a slot names no contact of the state");
            release_buffers(views, 5);
            return NULL;
        }
    }
    for (Py_ssize_t i = 0; i < m; ++i) {
        const int d = 9 + 3 * (int)slots[i];
        double world[3], rc[9], rcr[9], rt[9];
        apply3(x, measured + 3 * i, world);
        for (int a = 0; a < 3; ++a) {
            residual[3 * i + a] = world[a] + x[12 + a] - x[6 + d + a];
            for (int r = 0; r < n; ++r) {
                ph[r * rows + 3 * i + a] = p[r * n + 6 + a] - p[r * n + d + a];
            }
        }
        multiply3(x, noise + 9 * i, rc);
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < 3; ++b) {
                rt[a * 3 + b] = x[b * 3 + a];
            }
        }
        multiply3(rc, rt, rcr);
        for (Py_ssize_t j = 0; j < m; ++j) {
            for (int a = 0; a < 3; ++a) {
                for (int b = 0; b < 3; ++b) {
                    s[(3 * i + a) * rows + 3 * j + b] =
                        ph[(6 + a) * rows + 3 * j + b] - ph[(d + a) * rows + 3 * j + b]
                        + (i == j ? rcr[a * 3 + b] : 0.0);
                }
            }
        }
    }
    if (cholesky(rows, s) == 0) {
        ok = 1;
        for (int r = 0; r < n; ++r) {
            memcpy(row, ph + r * rows, sizeof(double) * (size_t)rows);
            cholesky_solve(rows, s, row);
            memcpy(gain + r * rows, row, sizeof(double) * (size_t)rows);
            double sum = 0.0;
            for (int c = 0; c < rows; ++c) {
                sum += row[c] * residual[c];
            }
            error[r] = sum;
        }
        for (int a = 0; a < n; ++a) {
            for (int b = 0; b <= a; ++b) {
                double sum = 0.0;
                for (int c = 0; c < rows; ++c) {
                    sum += gain[a * rows + c] * ph[b * rows + c];
                }
                p[a * n + b] -= sum;
                if (b != a) {
                    p[b * n + a] = p[a * n + b];
                }
            }
        }
        undo(x, contacts, error);
    }
    release_buffers(views, 5);
    return PyBool_FromLong(ok);
}

/* [x y z w] of a rotation matrix (Shepperd: the largest of the four first). */
static void quaternion_of(const double *r, double *q)
{
    const double trace = r[0] + r[4] + r[8];
    if (trace > r[0] && trace > r[4] && trace > r[8]) {
        const double s = 2.0 * sqrt(1.0 + trace);
        q[3] = 0.25 * s;
        q[0] = (r[7] - r[5]) / s;
        q[1] = (r[2] - r[6]) / s;
        q[2] = (r[3] - r[1]) / s;
    } else if (r[0] > r[4] && r[0] > r[8]) {
        const double s = 2.0 * sqrt(1.0 + r[0] - r[4] - r[8]);
        q[3] = (r[7] - r[5]) / s;
        q[0] = 0.25 * s;
        q[1] = (r[1] + r[3]) / s;
        q[2] = (r[2] + r[6]) / s;
    } else if (r[4] > r[8]) {
        const double s = 2.0 * sqrt(1.0 + r[4] - r[0] - r[8]);
        q[3] = (r[2] - r[6]) / s;
        q[0] = (r[1] + r[3]) / s;
        q[1] = 0.25 * s;
        q[2] = (r[5] + r[7]) / s;
    } else {
        const double s = 2.0 * sqrt(1.0 + r[8] - r[0] - r[4]);
        q[3] = (r[3] - r[1]) / s;
        q[0] = (r[2] + r[6]) / s;
        q[1] = (r[5] + r[7]) / s;
        q[2] = 0.25 * s;
    }
    if (q[3] < 0.0) {
        for (int i = 0; i < 4; ++i) {
            q[i] = -q[i];
        }
    }
}

/* out = T P T^T over the error rows `rows` (k of them), T 6 x k. */
static void mapped_covariance(const double *p, int n, const int *rows, int k, const double *t,
                              double *out)
{
    double tp[6 * 9];
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < k; ++j) {
            double sum = 0.0;
            for (int c = 0; c < k; ++c) {
                sum += t[i * k + c] * p[rows[c] * n + rows[j]];
            }
            tp[i * k + j] = sum;
        }
    }
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            double sum = 0.0;
            for (int c = 0; c < k; ++c) {
                sum += tp[i * k + c] * t[j * k + c];
            }
            out[i * 6 + j] = sum;
        }
    }
}

/* odometry(state, covariance, gyro, placement, gyro_variance, out): out gets the frame's
 * pose (7), pose covariance (36), twist in the frame (6) and its covariance (36). */
static PyObject *odometry(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    static const Py_ssize_t sizes[5] = {8, 8, 8, 8, 8};
    static const char *const names[5] = {"state", "covariance", "gyro", "placement", "out"};
    Py_buffer views[5];
    PyObject *ordered[5];
    int n;

    (void)module;
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError,
                        "odometry(state, covariance, gyro, placement, gyro_variance, out)");
        return NULL;
    }
    const double variance = PyFloat_AsDouble(args[4]);
    if (variance == -1.0 && PyErr_Occurred()) {
        return NULL;
    }
    ordered[0] = args[0];
    ordered[1] = args[1];
    ordered[2] = args[2];
    ordered[3] = args[3];
    ordered[4] = args[5];
    if (get_buffers(ordered, 5, views, sizes, names, 4, NULL) < 0) {
        return NULL;
    }
    const int contacts = contacts_of(&views[0], &views[1], &n);
    if (contacts < 0 || views[2].len != 24 || views[3].len != 96 || views[4].len != 85 * 8) {
        if (contacts >= 0) {
            PyErr_SetString(PyExc_ValueError, "gyro 3, placement 12 (R, t), out 85 float64s");
        }
        release_buffers(views, 5);
        return NULL;
    }
    const double *x = views[0].buf, *p = views[1].buf, *gyro = views[2].buf;
    const double *rf = views[3].buf, *offset = rf + 9;
    double *out = views[4].buf;
    double world[9], rate[3], lever[3], to_frame[9], rt[9], body_v[3], u[3], oc[9], lc[9];
    double pose_map[6 * 9], twist_map[6 * 6], sample[6 * 3];
    const int g = n - 6;
    const int pose_rows[9] = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    const int twist_rows[6] = {3, 4, 5, g, g + 1, g + 2};

    multiply3(x, rf, world);
    apply3(x, offset, lever);
    for (int i = 0; i < 3; ++i) {
        out[i] = x[12 + i] + lever[i];
        rate[i] = gyro[i] - x[n + i];
    }
    quaternion_of(world, out + 3);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            to_frame[i * 3 + j] = rf[j * 3 + i];
            rt[i * 3 + j] = x[j * 3 + i];
        }
    }
    apply3(rt, x + 9, body_v);
    cross_matrix(offset, oc);
    apply3(oc, rate, u);
    for (int i = 0; i < 3; ++i) {
        u[i] = body_v[i] - u[i];
    }
    apply3(to_frame, u, out + 43);
    apply3(to_frame, rate, out + 46);
    memset(pose_map, 0, sizeof(pose_map));
    double position_cross[9];
    cross_matrix(out, position_cross);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            pose_map[i * 9 + j] = -position_cross[i * 3 + j];
        }
        pose_map[i * 9 + 6 + i] = 1.0;
        pose_map[(3 + i) * 9 + i] = 1.0;
    }
    mapped_covariance(p, n, pose_rows, 9, pose_map, out + 7);
    multiply3(to_frame, rt, world);
    multiply3(to_frame, oc, lc);
    memset(twist_map, 0, sizeof(twist_map));
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            twist_map[i * 6 + j] = world[i * 3 + j];
            twist_map[i * 6 + 3 + j] = lc[i * 3 + j];
            twist_map[(3 + i) * 6 + 3 + j] = -to_frame[i * 3 + j];
            sample[i * 3 + j] = -lc[i * 3 + j];
            sample[(3 + i) * 3 + j] = to_frame[i * 3 + j];
        }
    }
    mapped_covariance(p, n, twist_rows, 6, twist_map, out + 49);
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            out[49 + i * 6 + j] += variance * (sample[i * 3] * sample[j * 3]
                                               + sample[i * 3 + 1] * sample[j * 3 + 1]
                                               + sample[i * 3 + 2] * sample[j * 3 + 2]);
        }
    }
    release_buffers(views, 5);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"propagate", (PyCFunction)(void (*)(void))propagate, METH_FASTCALL,
     "propagate(state, covariance, sample, noise, dt): one IMU sample (gyro, specific force)\n"
     "held for dt; noise = (gyro, accel, gyro walk, accel walk, contact walk, gravity xyz)."},
    {"correct", (PyCFunction)(void (*)(void))correct, METH_FASTCALL,
     "correct(state, covariance, measured, noise, slots) -> bool: correct with contact slots'\n"
     "positions measured in the IMU frame (m x 3) of covariance noise (m x 3 x 3); False,\n"
     "changing nothing, where the innovation is not positive definite."},
    {"odometry", (PyCFunction)(void (*)(void))odometry, METH_FASTCALL,
     "odometry(state, covariance, gyro, placement, gyro_variance, out): a frame at placement\n"
     "(R row-major, t) on the IMU: pose, pose covariance, twist, twist covariance into out (85)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_definition = {
    PyModuleDef_HEAD_INIT, "_invariant_ekf",
    "The contact-aided invariant EKF's propagation and correction in one call each.", -1,
    methods,
};

PyMODINIT_FUNC PyInit__invariant_ekf(void)
{
    return PyModule_Create(&module_definition);
}
