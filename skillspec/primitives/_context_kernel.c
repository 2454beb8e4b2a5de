/* SkillContext's per-tick arithmetic in C: the measurement in the task frame (observe) and the
 * set-point from task-frame quantities (command_task). skillspec/primitives/context.py documents the
 * quantities; this file follows it line by line. Offsets into RobotState.packed and
 * ImpedanceCommand.packed come from the Python layouts at construction; the scalars' from ss_layouts.h.
 */
#include "kernel.h"

/* SkillContext.scalars layout: SC_* macros generated from skillspec/layouts.py */
#include "ss_layouts.h"

/* the views argument, in layouts.CONTEXT_VIEWS order: V_X_TASK ... V_POSITION_D_TASK */
enum { SS_CONTEXT_VIEWS(SS_VIEW_INDEX) NVIEWS };
static const char *view_names[NVIEWS] = {SS_CONTEXT_VIEWS(SS_VIEW_NAME)};

typedef struct {
    PyObject_HEAD
    Py_buffer views[NVIEWS];
    double *v[NVIEWS];
    int bound, tare_pending;
    double rot[9], origin[3], alpha;
    /* offsets into RobotState.packed */
    Py_ssize_t state_size, st_pos, st_rot, st_twist, st_wext;
    /* offsets into ImpedanceCommand.packed */
    Py_ssize_t cmd_pos, cmd_rot, cmd_k, cmd_ff;
} ContextKernel;

static void release_views(ContextKernel *self) {
    if (self->bound)
        for (int i = 0; i < NVIEWS; i++) PyBuffer_Release(&self->views[i]);
    self->bound = 0;
}

static int ContextKernel_init(ContextKernel *self, PyObject *args, PyObject *kw) {
    static char *names[] = {"task_rotation", "task_origin", "force_alpha", "views", "state_offsets",
                            "command_offsets", NULL};
    PyObject *rot, *origin, *views;
    Py_ssize_t cmd_size;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOdO!(nnnnn)(nnnnn)", names, &rot, &origin, &self->alpha,
                                     &PyTuple_Type, &views, &self->state_size, &self->st_pos, &self->st_rot,
                                     &self->st_twist, &self->st_wext, &cmd_size, &self->cmd_pos, &self->cmd_rot,
                                     &self->cmd_k, &self->cmd_ff))
        return -1;
    release_views(self);
    Py_buffer vr, vo;
    double *r = ss_buffer(rot, 9, "task_rotation", &vr, 0);
    if (!r) return -1;
    memcpy(self->rot, r, sizeof self->rot);
    PyBuffer_Release(&vr);
    double *o = ss_buffer(origin, 3, "task_origin", &vo, 0);
    if (!o) return -1;
    memcpy(self->origin, o, sizeof self->origin);
    PyBuffer_Release(&vo);
    if (PyTuple_GET_SIZE(views) != NVIEWS) {
        PyErr_Format(PyExc_ValueError, "views: expected %d arrays", NVIEWS);
        return -1;
    }
    const Py_ssize_t sizes[NVIEWS] = {
        [V_X_TASK] = 3, [V_V_TASK] = 3, [V_WRENCH_EXT_TASK] = 6, [V_WRENCH_EXT_TASK_FILTERED] = 6,
        [V_WRENCH_ROBOT_TASK] = 6, [V_WRENCH_FF_TASK] = 6, [V_SCALARS] = SC_SIZE, [V_COMMAND] = cmd_size,
        [V_TOOL_ROTATION_D] = 9, [V_WRENCH_OFFSET_TASK] = 6, [V_POSITION_D_TASK] = 3,
    };
    for (int i = 0; i < NVIEWS; i++) {
        self->v[i] = ss_buffer(PyTuple_GET_ITEM(views, i), sizes[i], view_names[i], &self->views[i],
                               i != V_TOOL_ROTATION_D);
        if (!self->v[i]) {
            for (int k = 0; k < i; k++) PyBuffer_Release(&self->views[k]);
            return -1;
        }
    }
    self->bound = 1;
    self->tare_pending = 0;
    return 0;
}

static void ContextKernel_dealloc(ContextKernel *self) {
    release_views(self);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* observe(state_packed, wrench_robot_tcp (6,)): this tick's measurement in the task frame. */
static PyObject *ContextKernel_observe(ContextKernel *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "observe takes 2 arguments");
    if (!self->bound) return PyErr_Format(PyExc_RuntimeError, "ContextKernel is not initialised");
    Py_buffer vs, vw;
    double *s = ss_buffer(args[0], self->state_size, "state", &vs, 0);
    if (!s) return NULL;
    double *w_tcp = ss_buffer(args[1], 6, "wrench_robot_tcp", &vw, 0);
    if (!w_tcp) { PyBuffer_Release(&vs); return NULL; }
    const double *rt = self->rot; /* task rotation R; R^T v via ss_rot_t_vec */
    double dp[3], tcp_to_task[9];
    for (int i = 0; i < 3; i++) dp[i] = s[self->st_pos + i] - self->origin[i];
    ss_rot_t_vec(rt, dp, self->v[V_X_TASK]);
    ss_rot_t_vec(rt, s + self->st_twist, self->v[V_V_TASK]);
    double *we = self->v[V_WRENCH_EXT_TASK], *wf = self->v[V_WRENCH_EXT_TASK_FILTERED];
    double *wr = self->v[V_WRENCH_ROBOT_TASK];
    ss_rot_t_vec(rt, s + self->st_wext, we);
    ss_rot_t_vec(rt, s + self->st_wext + 3, we + 3);
    double *offset = self->v[V_WRENCH_OFFSET_TASK];
    if (self->tare_pending) { /* this reading is the zero of the wrench from now on */
        memcpy(offset, we, sizeof(double) * 6);
        self->tare_pending = 0;
    }
    for (int i = 0; i < 6; i++) we[i] -= offset[i];
    for (int i = 0; i < 6; i++) wf[i] += self->alpha * (we[i] - wf[i]);
    const double *ee = s + self->st_rot; /* R^T R_ee: the TCP frame's axes in the task frame */
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            tcp_to_task[3 * i + k] = rt[i] * ee[k] + rt[3 + i] * ee[3 + k] + rt[6 + i] * ee[6 + k];
    ss_rot_vec(tcp_to_task, w_tcp, wr);
    ss_rot_vec(tcp_to_task, w_tcp + 3, wr + 3);
    double *sc = self->v[V_SCALARS];
    sc[SC_DEPTH] = self->v[V_X_TASK][2];
    sc[SC_V_Z] = self->v[V_V_TASK][2];
    sc[SC_RESIDUAL_FORCE_Z] = wr[2] + we[2];
    sc[SC_AXIAL_CONTACT_FORCE] = -wf[2];
    sc[SC_CONTACT_FORCE_NORM] = sqrt(wf[0] * wf[0] + wf[1] * wf[1] + wf[2] * wf[2]);
    PyBuffer_Release(&vs); PyBuffer_Release(&vw);
    Py_RETURN_NONE;
}

/* command_task(position_task (3,), k_translational, k_rotational, wrench_ff_task (6,) or None). */
static PyObject *ContextKernel_command_task(ContextKernel *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 4) return PyErr_Format(PyExc_TypeError, "command_task takes 4 arguments");
    if (!self->bound) return PyErr_Format(PyExc_RuntimeError, "ContextKernel is not initialised");
    double kt = PyFloat_AsDouble(args[1]), kr = PyFloat_AsDouble(args[2]);
    if (PyErr_Occurred()) return NULL;
    Py_buffer vp, vf;
    double *p = ss_buffer(args[0], 3, "position_task", &vp, 0);
    if (!p) return NULL;
    double *ff = NULL;
    if (args[3] != Py_None) {
        ff = ss_buffer(args[3], 6, "wrench_ff_task", &vf, 0);
        if (!ff) { PyBuffer_Release(&vp); return NULL; }
    }
    double *cmd = self->v[V_COMMAND], *wff = self->v[V_WRENCH_FF_TASK], rp[3];
    memmove(self->v[V_POSITION_D_TASK], p, sizeof(double) * 3); /* memmove: p may be that array itself */
    ss_rot_vec(self->rot, p, rp);
    for (int i = 0; i < 3; i++) cmd[self->cmd_pos + i] = self->origin[i] + rp[i];
    memcpy(cmd + self->cmd_rot, self->v[V_TOOL_ROTATION_D], sizeof(double) * 9);
    for (int i = 0; i < 3; i++) {
        cmd[self->cmd_k + i] = kt;
        cmd[self->cmd_k + 3 + i] = kr;
    }
    if (ff) {
        memmove(wff, ff, sizeof(double) * 6); /* memmove: ff may be wrench_ff_task itself */
        ss_rot_vec(self->rot, wff, cmd + self->cmd_ff);
        ss_rot_vec(self->rot, wff + 3, cmd + self->cmd_ff + 3);
        PyBuffer_Release(&vf);
    } else {
        memset(wff, 0, sizeof(double) * 6);
        memset(cmd + self->cmd_ff, 0, sizeof(double) * 6);
    }
    PyBuffer_Release(&vp);
    Py_RETURN_NONE;
}

/* tare(): the next observe's external wrench becomes the offset subtracted from every later one. */
static PyObject *ContextKernel_tare(ContextKernel *self, PyObject *unused) {
    if (!self->bound) return PyErr_Format(PyExc_RuntimeError, "ContextKernel is not initialised");
    self->tare_pending = 1;
    Py_RETURN_NONE;
}

static PyMethodDef ContextKernel_methods[] = {
    {"tare", (PyCFunction)ContextKernel_tare, METH_NOARGS,
     "tare(): zero the external wrench on the next observe (its reading becomes wrench_offset_task)."},
    {"observe", (PyCFunction)(void (*)(void))ContextKernel_observe, METH_FASTCALL,
     "observe(state_packed, wrench_robot_tcp): the measurement in the task frame."},
    {"command_task", (PyCFunction)(void (*)(void))ContextKernel_command_task, METH_FASTCALL,
     "command_task(position_task, k_translational, k_rotational, wrench_ff_task or None)."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject ContextKernelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "skillspec.primitives._context_kernel.ContextKernel",
    .tp_doc = "ContextKernel(task_rotation, task_origin, force_alpha, views, state_offsets, command_offsets).",
    .tp_basicsize = sizeof(ContextKernel),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)ContextKernel_init,
    .tp_dealloc = (destructor)ContextKernel_dealloc,
    .tp_methods = ContextKernel_methods,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_context_kernel", "C kernel of SkillContext.", -1, NULL,
};

PyMODINIT_FUNC PyInit__context_kernel(void) {
    PyObject *m = ss_module_with_type(&module, &ContextKernelType, "ContextKernel");
    if (!m) return NULL;
    SS_EXPORT_DICT(m, "SCALARS", SS_SCALARS_LAYOUT, SS_OFFSET_ENTRY);
    SS_EXPORT_INT(m, "SCALARS_SIZE", SC_SIZE);
    SS_EXPORT_NAMES(m, "CONTEXT_VIEWS", SS_CONTEXT_VIEWS, SS_VIEW_NAME_ENTRY);
    return m;
}
