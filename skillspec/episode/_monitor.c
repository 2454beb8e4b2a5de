/* The episode loop's per-tick bookkeeping in C: ground-truth metrics and one trace row.
 *
 * Per tick: x_true = R_true^T (p_tcp - o_true) (the TCP in the true hole frame), the running sum of
 * |x_true - goal| (Eq. 11's distance), the maximum estimated and true contact force, and, when
 * recording, one row of the trace table. The row is a list of segments fixed at construction
 * (skillspec/episode/runner.py builds it from TRACE_COLUMNS): arrays that keep their identity across
 * ticks are bound once, the rest (time, state, tau, leaf) come with each call.
 */
#include "kernel.h"

enum { SEG_ARRAY, SEG_TIME, SEG_X_TRUE, SEG_STATE, SEG_TAU, SEG_LEAF };
#define MAX_SEGMENTS 64

typedef struct {
    int kind;
    Py_ssize_t offset, size; /* offset into the state for SEG_STATE */
    double *src;             /* SEG_ARRAY */
} Segment;

typedef struct {
    PyObject_HEAD
    double rot[9], origin[3], goal[3];
    Py_ssize_t state_size, st_pos, st_true, force_index, nv;
    Py_buffer v_scalars, v_x_true, v_table;
    double *scalars, *x_true, *table;
    Py_buffer v_seg[MAX_SEGMENTS];
    Segment seg[MAX_SEGMENTS];
    int nseg, nbound, bound, has_table;
    Py_ssize_t width, capacity, length;
    double distance_sum, max_force, max_force_true;
} Monitor;

static void release(Monitor *self) {
    for (int i = 0; i < self->nbound; i++) PyBuffer_Release(&self->v_seg[i]);
    self->nbound = 0;
    if (self->bound) {
        PyBuffer_Release(&self->v_scalars);
        PyBuffer_Release(&self->v_x_true);
        if (self->has_table) PyBuffer_Release(&self->v_table);
    }
    self->bound = self->has_table = 0;
}

static int parse_segments(Monitor *self, PyObject *segments) {
    Py_ssize_t n = PyTuple_GET_SIZE(segments);
    if (n > MAX_SEGMENTS) {
        PyErr_Format(PyExc_ValueError, "at most %d segments", MAX_SEGMENTS);
        return -1;
    }
    self->width = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *item = PyTuple_GET_ITEM(segments, i);
        const char *kind;
        PyObject *arg = NULL;
        Py_ssize_t size = 0;
        Segment *s = &self->seg[i];
        if (!PyTuple_Check(item) || !PyArg_ParseTuple(item, "s|On", &kind, &arg, &size)) {
            PyErr_Format(PyExc_ValueError, "segment %zd: expected (kind[, array | offset, size])", i);
            return -1;
        }
        s->offset = 0;
        s->src = NULL;
        if (strcmp(kind, "array") == 0) {
            Py_buffer *v = &self->v_seg[self->nbound];
            if (PyObject_GetBuffer(arg, v, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) return -1;
            if (v->itemsize != 8 || strcmp(v->format, "d") != 0) {
                PyBuffer_Release(v);
                PyErr_Format(PyExc_ValueError, "segment %zd: expected a float64 array", i);
                return -1;
            }
            self->nbound++;
            s->kind = SEG_ARRAY;
            s->src = (double *)v->buf;
            s->size = v->len / 8;
        } else if (strcmp(kind, "time") == 0) {
            s->kind = SEG_TIME; s->size = 1;
        } else if (strcmp(kind, "x_true") == 0) {
            s->kind = SEG_X_TRUE; s->size = 3;
        } else if (strcmp(kind, "tau") == 0) {
            s->kind = SEG_TAU; s->size = self->nv;
        } else if (strcmp(kind, "leaf") == 0) {
            s->kind = SEG_LEAF; s->size = 1;
        } else if (strcmp(kind, "state") == 0) {
            Py_ssize_t offset = arg ? PyLong_AsSsize_t(arg) : -1;
            if (offset < 0 || size < 1 || offset + size > self->state_size) {
                PyErr_Clear();
                PyErr_Format(PyExc_ValueError, "segment %zd: state slice out of range", i);
                return -1;
            }
            s->kind = SEG_STATE; s->offset = offset; s->size = size;
        } else {
            PyErr_Format(PyExc_ValueError, "segment %zd: unknown kind '%s'", i, kind);
            return -1;
        }
        self->width += s->size;
    }
    self->nseg = (int)n;
    return 0;
}

static int Monitor_init(Monitor *self, PyObject *args, PyObject *kw) {
    static char *names[] = {"hole_frame_true", "goal", "state_offsets", "nv", "scalars", "force_index",
                            "x_true", "segments", "table", NULL};
    PyObject *frame, *goal, *scalars, *x_true, *segments, *table;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO(nnn)nOnOO!O", names, &frame, &goal, &self->state_size,
                                     &self->st_pos, &self->st_true, &self->nv, &scalars, &self->force_index,
                                     &x_true, &PyTuple_Type, &segments, &table))
        return -1;
    release(self);
    Py_buffer vf, vg;
    double *f = ss_buffer(frame, 16, "hole_frame_true", &vf, 0);
    if (!f) return -1;
    for (int i = 0; i < 3; i++) {
        for (int k = 0; k < 3; k++) self->rot[3 * i + k] = f[4 * i + k];
        self->origin[i] = f[4 * i + 3];
    }
    PyBuffer_Release(&vf);
    double *g = ss_buffer(goal, 3, "goal", &vg, 0);
    if (!g) return -1;
    memcpy(self->goal, g, sizeof self->goal);
    PyBuffer_Release(&vg);
    if (PyObject_GetBuffer(scalars, &self->v_scalars, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) return -1;
    if (self->v_scalars.itemsize != 8 || self->force_index < 0 || self->force_index >= self->v_scalars.len / 8) {
        PyBuffer_Release(&self->v_scalars);
        PyErr_SetString(PyExc_ValueError, "scalars: float64 array holding force_index expected");
        return -1;
    }
    self->scalars = (double *)self->v_scalars.buf;
    self->x_true = ss_buffer(x_true, 3, "x_true", &self->v_x_true, 1);
    if (!self->x_true) { PyBuffer_Release(&self->v_scalars); return -1; }
    self->bound = 1;
    if (parse_segments(self, segments) != 0) { release(self); return -1; }
    self->has_table = 0;
    self->capacity = 0;
    if (table != Py_None) {
        if (PyObject_GetBuffer(table, &self->v_table, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) != 0) {
            release(self);
            return -1;
        }
        self->has_table = 1;
        if (self->v_table.itemsize != 8 || strcmp(self->v_table.format, "d") != 0 ||
            (self->v_table.len / 8) % self->width != 0) {
            release(self);
            PyErr_Format(PyExc_ValueError, "table: float64 array of rows of %zd values expected", self->width);
            return -1;
        }
        self->table = (double *)self->v_table.buf;
        self->capacity = self->v_table.len / 8 / self->width;
    }
    self->length = 0;
    self->distance_sum = self->max_force = self->max_force_true = 0.0;
    return 0;
}

static void Monitor_dealloc(Monitor *self) {
    release(self);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* tcp_in_hole(state_packed): x_true of the state into the bound x_true (no metrics, no row). */
static void compute_x_true(Monitor *self, const double *s) {
    double dp[3];
    for (int i = 0; i < 3; i++) dp[i] = s[self->st_pos + i] - self->origin[i];
    ss_rot_t_vec(self->rot, dp, self->x_true);
}

/* tick(time, state_packed, tau (nv,), leaf): metrics of this tick and, when recording, its trace row. */
static PyObject *Monitor_tick(Monitor *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 4) return PyErr_Format(PyExc_TypeError, "tick takes 4 arguments");
    if (!self->bound) return PyErr_Format(PyExc_RuntimeError, "EpisodeMonitor is not initialised");
    double time = PyFloat_AsDouble(args[0]);
    long leaf = PyLong_AsLong(args[3]);
    if (PyErr_Occurred()) return NULL;
    Py_buffer vs, vt;
    double *s = ss_buffer(args[1], self->state_size, "state", &vs, 0);
    if (!s) return NULL;
    double *tau = ss_buffer(args[2], self->nv, "tau", &vt, 0);
    if (!tau) { PyBuffer_Release(&vs); return NULL; }
    compute_x_true(self, s);
    double d[3], *ft = s + self->st_true;
    for (int i = 0; i < 3; i++) d[i] = self->x_true[i] - self->goal[i];
    self->distance_sum += sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double force = self->scalars[self->force_index];
    if (force > self->max_force) self->max_force = force;
    double f_true = sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
    if (f_true > self->max_force_true) self->max_force_true = f_true;
    if (self->has_table) {
        if (self->length >= self->capacity) {
            PyBuffer_Release(&vs); PyBuffer_Release(&vt);
            return PyErr_Format(PyExc_IndexError, "trace table full (%zd rows)", self->capacity);
        }
        double *row = self->table + self->length * self->width;
        for (int i = 0; i < self->nseg; i++) {
            const Segment *g = &self->seg[i];
            switch (g->kind) {
            case SEG_ARRAY: memcpy(row, g->src, sizeof(double) * g->size); break;
            case SEG_TIME: row[0] = time; break;
            case SEG_X_TRUE: memcpy(row, self->x_true, sizeof(double) * 3); break;
            case SEG_STATE: memcpy(row, s + g->offset, sizeof(double) * g->size); break;
            case SEG_TAU: memcpy(row, tau, sizeof(double) * g->size); break;
            case SEG_LEAF: row[0] = (double)leaf; break;
            }
            row += g->size;
        }
        self->length++;
    }
    PyBuffer_Release(&vs); PyBuffer_Release(&vt);
    Py_RETURN_NONE;
}

/* tcp_in_hole(state_packed): only x_true (for the state after the last tick). */
static PyObject *Monitor_tcp_in_hole(Monitor *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 1) return PyErr_Format(PyExc_TypeError, "tcp_in_hole takes 1 argument");
    if (!self->bound) return PyErr_Format(PyExc_RuntimeError, "EpisodeMonitor is not initialised");
    Py_buffer vs;
    double *s = ss_buffer(args[0], self->state_size, "state", &vs, 0);
    if (!s) return NULL;
    compute_x_true(self, s);
    PyBuffer_Release(&vs);
    Py_RETURN_NONE;
}

static PyObject *get_length(Monitor *self, void *c) { return PyLong_FromSsize_t(self->length); }
static PyObject *get_width(Monitor *self, void *c) { return PyLong_FromSsize_t(self->width); }
static PyObject *get_distance_sum(Monitor *self, void *c) { return PyFloat_FromDouble(self->distance_sum); }
static PyObject *get_max_force(Monitor *self, void *c) { return PyFloat_FromDouble(self->max_force); }
static PyObject *get_max_force_true(Monitor *self, void *c) { return PyFloat_FromDouble(self->max_force_true); }

static PyGetSetDef Monitor_getset[] = {
    {"length", (getter)get_length, NULL, "rows recorded", NULL},
    {"width", (getter)get_width, NULL, "values per row", NULL},
    {"distance_sum", (getter)get_distance_sum, NULL, "sum over ticks of |x_true - goal|, m", NULL},
    {"max_force", (getter)get_max_force, NULL, "largest filtered estimated contact force, N", NULL},
    {"max_force_true", (getter)get_max_force_true, NULL, "largest true contact force, N", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef Monitor_methods[] = {
    {"tick", (PyCFunction)(void (*)(void))Monitor_tick, METH_FASTCALL,
     "tick(time, state_packed, tau, leaf): metrics and trace row of one tick."},
    {"tcp_in_hole", (PyCFunction)(void (*)(void))Monitor_tcp_in_hole, METH_FASTCALL,
     "tcp_in_hole(state_packed): x_true only."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject MonitorType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "skillspec.episode._monitor.EpisodeMonitor",
    .tp_doc = "EpisodeMonitor(hole_frame_true, goal, state_offsets, nv, scalars, force_index, x_true, "
              "segments, table): per-tick metrics and trace rows.",
    .tp_basicsize = sizeof(Monitor),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Monitor_init,
    .tp_dealloc = (destructor)Monitor_dealloc,
    .tp_methods = Monitor_methods,
    .tp_getset = Monitor_getset,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_monitor", "C kernel of the episode loop's metrics and trace rows.", -1, NULL,
};

PyMODINIT_FUNC PyInit__monitor(void) {
    PyObject *m = ss_module_with_type(&module, &MonitorType, "EpisodeMonitor");
    if (!m) return NULL;
    return m;
}
