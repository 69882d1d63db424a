/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * The buffer checks the compiled helpers share: C-contiguous buffers of the item sizes asked.
 */

#ifndef WBK_ROS_CORE_BUFFERS_H
#define WBK_ROS_CORE_BUFFERS_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

/* Get a C-contiguous buffer of `itemsize` items, writable if asked; set an error otherwise. */
static int get_buffer(PyObject *object, Py_buffer *view, Py_ssize_t itemsize, int writable,
                      const char *what)
{
    int flags = PyBUF_C_CONTIGUOUS | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(object, view, flags) < 0) {
        return -1;
    }
    if (view->itemsize != itemsize) {
        PyErr_Format(PyExc_TypeError, "%s: items of %zd bytes, %zd needed", what,
                     view->itemsize, itemsize);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* Get args[i] as buffers of sizes[i]-byte items for i < n, those from `writable` on writable;
 * an args[i] that is None (where nullable[i]) gets a view with no object. On failure release
 * what was got and return -1 with the error set. */
static inline int get_buffers(PyObject *const *args, Py_ssize_t n, Py_buffer *views,
                              const Py_ssize_t *sizes, const char *const *names,
                              Py_ssize_t writable, const int *nullable)
{
    for (Py_ssize_t i = 0; i < n; ++i) {
        if (nullable != NULL && nullable[i] && args[i] == Py_None) {
            views[i].obj = NULL;
            continue;
        }
        if (get_buffer(args[i], &views[i], sizes[i], i >= writable, names[i]) < 0) {
            while (i > 0) {
                if (views[--i].obj != NULL) {
                    PyBuffer_Release(&views[i]);
                }
            }
            return -1;
        }
    }
    return 0;
}

/* Release the buffers get_buffers got. */
static inline void release_buffers(Py_buffer *views, Py_ssize_t n)
{
    for (Py_ssize_t i = 0; i < n; ++i) {
        if (views[i].obj != NULL) {
            PyBuffer_Release(&views[i]);
        }
    }
}

#endif
