/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * Cholesky factorization and solves of small symmetric positive definite systems, shared by the
 * compiled helpers (normal equations of stance contacts, the base filter's innovation).
 */

#ifndef WBK_ROS_CORE_CHOLESKY_H
#define WBK_ROS_CORE_CHOLESKY_H

#include <math.h>

#define PIVOT_TOLERANCE 1e-12 /* a pivot below this share of the largest diagonal: singular */

/* Factor the symmetric positive definite n x n matrix a (row-major) in place: its lower
 * triangle becomes L with a = L L^T. Return -1 for a pivot that is not clearly positive. */
static inline int cholesky(int n, double *a)
{
    double largest = 0.0;
    for (int i = 0; i < n; ++i) {
        largest = fmax(largest, a[i * n + i]);
    }
    if (!(largest > 0.0)) {
        return -1;
    }
    for (int j = 0; j < n; ++j) {
        double pivot = a[j * n + j];
        for (int k = 0; k < j; ++k) {
            pivot -= a[j * n + k] * a[j * n + k];
        }
        if (!(pivot > PIVOT_TOLERANCE * largest)) {
            return -1;
        }
        pivot = sqrt(pivot);
        a[j * n + j] = pivot;
        for (int i = j + 1; i < n; ++i) {
            double sum = a[i * n + j];
            for (int k = 0; k < j; ++k) {
                sum -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = sum / pivot;
        }
    }
    return 0;
}

/* Solve L L^T x = b in place (b becomes x), L from cholesky(). */
static inline void cholesky_solve(int n, const double *l, double *b)
{
    for (int i = 0; i < n; ++i) {
        double sum = b[i];
        for (int k = 0; k < i; ++k) {
            sum -= l[i * n + k] * b[k];
        }
        b[i] = sum / l[i * n + i];
    }
    for (int i = n - 1; i >= 0; --i) {
        double sum = b[i];
        for (int k = i + 1; k < n; ++k) {
            sum -= l[k * n + i] * b[k];
        }
        b[i] = sum / l[i * n + i];
    }
}

#endif
