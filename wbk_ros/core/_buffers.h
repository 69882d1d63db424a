/*
 * Copyright 2026 wbk_ros developers
 * SPDX-License-Identifier: Apache-2.0
 *
 * The buffer check the compiled helpers share: a C-contiguous buffer of the item size asked.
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

#endif
