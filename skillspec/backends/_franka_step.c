/* One 1 kHz control period of the simulated Franka, in C: what MujocoFrankaBackend.step documents.
 *
 * torque rate + magnitude limits -> qfrc_applied -> mj_step2 (x substeps) -> Franka-style external
 * wrench estimate -> ground-truth contact wrench -> mj_step1 -> packed RobotState.
 * MuJoCo is called through the function pointers of the libmujoco the Python bindings loaded (passed in
 * by mujoco_franka.py via ctypes), so this module needs neither MuJoCo's headers nor a link step, and
 * runs exactly the MuJoCo calls the Python implementation made, in the same order.
 */
#include "kernel.h"

#define NV 7

/* RobotState.packed layout (see skillspec/backends/base.py) */
enum {
    ST_Q = 0, ST_DQ = 7, ST_TAU_J = 14, ST_TAU_CMD = 21, ST_EE_POSITION = 28, ST_EE_ROTATION = 31,
    ST_EE_TWIST = 40, ST_WRENCH_EXT_HAT = 46, ST_CONTACT_WRENCH_TRUE = 52, ST_SIZE = 58
};

/* status codes of step() */
enum { STEP_OK = 0, STEP_NONFINITE_TORQUE = 1, STEP_DIVERGED = 2 };

typedef void (*fn_md)(const void *m, void *d);
typedef void (*fn_mulM)(const void *m, const void *d, double *res, const double *vec);
typedef void (*fn_jacSite)(const void *m, const void *d, double *jacp, double *jacr, int site);
typedef void (*fn_mulMatMatT)(double *res, const double *a, const double *b, int r1, int c1, int r2);
typedef int (*fn_cholFactor)(double *mat, int n, double mindiag);
typedef void (*fn_mulMatVec)(double *res, const double *mat, const double *vec, int nr, int nc);
typedef void (*fn_cholSolve)(double *res, const double *mat, const double *vec, int n);
typedef void (*fn_transformSpatial)(double res[6], const double vec[6], int flg_force, const double newpos[3],
                                    const double oldpos[3], const double rotnew2old[9]);
typedef void (*fn_objectVelocity)(const void *m, const void *d, int objtype, int objid, double res[6],
                                  int flg_local);

enum { V_QPOS, V_QVEL, V_APPLIED, V_PASSIVE, V_BIAS, V_TCP_POS, V_TCP_MAT, V_PEG_CFRC, V_ROOT_COM, V_STATE, NVIEWS };
static const char *view_names[NVIEWS] = {"qpos", "qvel", "qfrc_applied", "qfrc_passive", "qfrc_bias",
                                         "tcp_pos", "tcp_mat", "peg_cfrc", "root_com", "state"};
static const Py_ssize_t view_sizes[NVIEWS] = {NV, NV, NV, NV, NV, 3, 9, 6, 3, ST_SIZE};

typedef struct {
    PyObject_HEAD
    PyObject *model_obj, *data_obj; /* kept alive: the pointers below point into them */
    void *m, *d;
    fn_md step1, step2, rne_post_constraint;
    fn_mulM mul_m;
    fn_jacSite jac_site;
    fn_mulMatMatT mul_mat_mat_t;
    fn_cholFactor chol_factor;
    fn_mulMatVec mul_mat_vec;
    fn_cholSolve chol_solve;
    fn_transformSpatial transform_spatial;
    fn_objectVelocity object_velocity;
    Py_buffer views[NVIEWS];
    double *v[NVIEWS];
    int bound;
    int tcp_site, obj_site, nsub, contact_wrench;
    double rate_step, rate_step_sq, inv_dt, diverged_speed_sq;
    double torque_limit[NV], inv_torque_limit[NV];
    double tau_prev[NV], dq_prev[NV], tau_j[NV], wrench_hat[6], wrench_true[6];
    double jac[6 * NV], jjt[36], rhs[6];
    long long torque_violations, rate_violations;
} StepKernel;

static void release_views(StepKernel *self) {
    if (self->bound)
        for (int i = 0; i < NVIEWS; i++) PyBuffer_Release(&self->views[i]);
    self->bound = 0;
    Py_CLEAR(self->model_obj);
    Py_CLEAR(self->data_obj);
}

static int StepKernel_init(StepKernel *self, PyObject *args, PyObject *kw) {
    static char *names[] = {"model", "data", "functions", "views", "torque_limit", "tcp_site", "obj_site",
                            "substeps", "control_period", "torque_rate_limit", "diverged_joint_speed",
                            "contact_wrench", NULL};
    PyObject *model, *data, *functions, *views, *limit;
    double dt, rate_limit, diverged_speed;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOO!O!Oiiidddp", names, &model, &data, &PyDict_Type, &functions,
                                     &PyTuple_Type, &views, &limit, &self->tcp_site, &self->obj_site,
                                     &self->nsub, &dt, &rate_limit, &diverged_speed, &self->contact_wrench))
        return -1;
    release_views(self);
    if (self->nsub < 1 || !(dt > 0.0)) {
        PyErr_SetString(PyExc_ValueError, "substeps must be >= 1 and control_period > 0");
        return -1;
    }
    /* model/data addresses: the bindings' MjModel._address / MjData._address */
    PyObject *am = PyObject_GetAttrString(model, "_address"), *ad = PyObject_GetAttrString(data, "_address");
    if (!am || !ad) { Py_XDECREF(am); Py_XDECREF(ad); return -1; }
    self->m = PyLong_AsVoidPtr(am);
    self->d = PyLong_AsVoidPtr(ad);
    Py_DECREF(am); Py_DECREF(ad);
    if (PyErr_Occurred()) return -1;

    struct { const char *name; void **slot; } fns[] = {
        {"mj_step1", (void **)&self->step1}, {"mj_step2", (void **)&self->step2},
        {"mj_rnePostConstraint", (void **)&self->rne_post_constraint}, {"mj_mulM", (void **)&self->mul_m},
        {"mj_jacSite", (void **)&self->jac_site}, {"mju_mulMatMatT", (void **)&self->mul_mat_mat_t},
        {"mju_cholFactor", (void **)&self->chol_factor}, {"mju_mulMatVec", (void **)&self->mul_mat_vec},
        {"mju_cholSolve", (void **)&self->chol_solve}, {"mju_transformSpatial", (void **)&self->transform_spatial},
        {"mj_objectVelocity", (void **)&self->object_velocity},
    };
    for (size_t i = 0; i < sizeof fns / sizeof fns[0]; i++) {
        PyObject *addr = PyDict_GetItemString(functions, fns[i].name);
        if (!addr) {
            PyErr_Format(PyExc_KeyError, "functions: missing MuJoCo function '%s'", fns[i].name);
            return -1;
        }
        *fns[i].slot = PyLong_AsVoidPtr(addr);
        if (PyErr_Occurred()) return -1;
        if (!*fns[i].slot) {
            PyErr_Format(PyExc_ValueError, "functions: null address for '%s'", fns[i].name);
            return -1;
        }
    }
    if (PyTuple_GET_SIZE(views) != NVIEWS) {
        PyErr_Format(PyExc_ValueError, "views: expected %d arrays", NVIEWS);
        return -1;
    }
    for (int i = 0; i < NVIEWS; i++) {
        self->v[i] = ss_buffer(PyTuple_GET_ITEM(views, i), view_sizes[i], view_names[i], &self->views[i], 1);
        if (!self->v[i]) {
            for (int k = 0; k < i; k++) PyBuffer_Release(&self->views[k]);
            return -1;
        }
    }
    self->bound = 1;
    Py_buffer vl;
    double *lim = ss_buffer(limit, NV, "torque_limit", &vl, 0);
    if (!lim) return -1;
    for (int j = 0; j < NV; j++) {
        self->torque_limit[j] = lim[j];
        self->inv_torque_limit[j] = 1.0 / lim[j];
    }
    PyBuffer_Release(&vl);
    Py_INCREF(model); self->model_obj = model;
    Py_INCREF(data); self->data_obj = data;
    self->rate_step = rate_limit * dt;
    self->rate_step_sq = self->rate_step * self->rate_step;
    self->inv_dt = 1.0 / dt;
    self->diverged_speed_sq = diverged_speed * diverged_speed;
    return 0;
}

static void StepKernel_dealloc(StepKernel *self) {
    release_views(self);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int need_bound(StepKernel *self) {
    if (!self->bound) PyErr_SetString(PyExc_RuntimeError, "StepKernel is not initialised");
    return self->bound ? 0 : -1;
}

/* Write the current state into the bound packed RobotState buffer. */
static void pack(StepKernel *self) {
    double *s = self->v[V_STATE], vel[6];
    memcpy(s + ST_Q, self->v[V_QPOS], sizeof(double) * NV);
    memcpy(s + ST_DQ, self->v[V_QVEL], sizeof(double) * NV);
    memcpy(s + ST_TAU_J, self->tau_j, sizeof(double) * NV);
    memcpy(s + ST_TAU_CMD, self->tau_prev, sizeof(double) * NV);
    memcpy(s + ST_EE_POSITION, self->v[V_TCP_POS], sizeof(double) * 3);
    memcpy(s + ST_EE_ROTATION, self->v[V_TCP_MAT], sizeof(double) * 9);
    self->object_velocity(self->m, self->d, self->obj_site, self->tcp_site, vel, 0);
    memcpy(s + ST_EE_TWIST, vel + 3, sizeof(double) * 3); /* MuJoCo gives (rot, lin) */
    memcpy(s + ST_EE_TWIST + 3, vel, sizeof(double) * 3);
    memcpy(s + ST_WRENCH_EXT_HAT, self->wrench_hat, sizeof(double) * 6);
    memcpy(s + ST_CONTACT_WRENCH_TRUE, self->wrench_true, sizeof(double) * 6);
}

/* reset(tau_prev (7,)): start of an episode at rest; the previous torque is tau_prev (gravity). */
static PyObject *StepKernel_reset(StepKernel *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 1) return PyErr_Format(PyExc_TypeError, "reset takes 1 argument");
    if (need_bound(self)) return NULL;
    Py_buffer vt;
    double *tau = ss_buffer(args[0], NV, "tau_prev", &vt, 0);
    if (!tau) return NULL;
    memcpy(self->tau_prev, tau, sizeof self->tau_prev);
    memcpy(self->tau_j, tau, sizeof self->tau_j);
    PyBuffer_Release(&vt);
    memset(self->dq_prev, 0, sizeof self->dq_prev);
    memset(self->wrench_hat, 0, sizeof self->wrench_hat);
    memset(self->wrench_true, 0, sizeof self->wrench_true);
    self->torque_violations = self->rate_violations = 0;
    pack(self);
    Py_RETURN_NONE;
}

/* Clip the torque rate then the magnitude (Franka limits) into out; -1 for a non-finite command. */
static int limit_torque(StepKernel *self, const double *tau, double *out) {
    double sq = 0.0;
    for (int j = 0; j < NV; j++) {
        out[j] = tau[j] - self->tau_prev[j];
        sq += out[j] * out[j];
    }
    if (!(sq <= self->rate_step_sq)) { /* also catches NaN */
        double worst = 0.0;
        for (int j = 0; j < NV; j++) {
            if (!isfinite(out[j])) return -1;
            if (fabs(out[j]) > worst) worst = fabs(out[j]);
        }
        if (worst > self->rate_step) {
            self->rate_violations++;
            for (int j = 0; j < NV; j++) out[j] = fmin(fmax(out[j], -self->rate_step), self->rate_step);
        }
    }
    double scaled = 0.0, over = 0;
    for (int j = 0; j < NV; j++) {
        out[j] += self->tau_prev[j];
        double s = out[j] * self->inv_torque_limit[j];
        scaled += s * s;
    }
    if (!(scaled <= 1.0)) {
        for (int j = 0; j < NV; j++) over += fabs(out[j]) > self->torque_limit[j];
        if (over) {
            self->torque_violations++;
            for (int j = 0; j < NV; j++)
                out[j] = fmin(fmax(out[j], -self->torque_limit[j]), self->torque_limit[j]);
        }
    }
    return 0;
}

/* External wrench from joint torques + model (Franka-like) and from contacts (ground truth); runs after
 * mj_step2, while M, h and the kinematics still belong to the state before the step. */
static void estimate(StepKernel *self, int ncon) {
    double qdd[NV], mqdd[NV];
    const double *qvel = self->v[V_QVEL];
    for (int j = 0; j < NV; j++) {
        qdd[j] = qvel[j] - self->dq_prev[j]; /* dt * qdd */
        self->dq_prev[j] = qvel[j];
    }
    self->mul_m(self->m, self->d, mqdd, qdd);
    const double *bias = self->v[V_BIAS];
    for (int j = 0; j < NV; j++) {
        mqdd[j] *= self->inv_dt;
        mqdd[j] += bias[j];
        mqdd[j] -= self->tau_j[j]; /* tau_ext = M qdd + h - tau_J */
    }
    self->jac_site(self->m, self->d, self->jac, self->jac + 3 * NV, self->tcp_site);
    /* least-squares (J^T)^+ tau_ext = (J J^T)^-1 J tau_ext */
    self->mul_mat_mat_t(self->jjt, self->jac, self->jac, 6, NV, 6);
    self->chol_factor(self->jjt, 6, 0.0);
    self->mul_mat_vec(self->rhs, self->jac, mqdd, 6, NV);
    self->chol_solve(self->wrench_hat, self->jjt, self->rhs, 6);
    if (!self->contact_wrench) return;
    if (ncon) {
        static const double eye9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
        double sp[6];
        self->rne_post_constraint(self->m, self->d);
        /* cfrc_ext is (torque, force) about the subtree com: move it to the TCP, reorder */
        self->transform_spatial(sp, self->v[V_PEG_CFRC], 1, self->v[V_TCP_POS], self->v[V_ROOT_COM], eye9);
        memcpy(self->wrench_true, sp + 3, sizeof(double) * 3);
        memcpy(self->wrench_true + 3, sp, sizeof(double) * 3);
    } else {
        memset(self->wrench_true, 0, sizeof self->wrench_true);
    }
}

/* step(tau (7,), ncon) -> status: one control period; the packed state is updated when status is 0.
 * ncon is the number of contacts of the current (pre-step) state, i.e. MjData.ncon before the call. */
static PyObject *StepKernel_step(StepKernel *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "step takes 2 arguments");
    if (need_bound(self)) return NULL;
    Py_buffer vt;
    double *tau = ss_buffer(args[0], NV, "tau", &vt, 0);
    if (!tau) return NULL;
    int ncon = PyLong_AsLong(args[1]);
    if (ncon == -1 && PyErr_Occurred()) { PyBuffer_Release(&vt); return NULL; }
    double cmd[NV];
    int bad = limit_torque(self, tau, cmd);
    PyBuffer_Release(&vt);
    if (bad) return PyLong_FromLong(STEP_NONFINITE_TORQUE);
    double *applied = self->v[V_APPLIED];
    const double *passive = self->v[V_PASSIVE];
    for (int j = 0; j < NV; j++) {
        applied[j] = cmd[j];
        self->tau_j[j] = cmd[j] + passive[j]; /* link-side torque: actuator minus joint damping */
    }
    for (int i = 0; i < self->nsub; i++) {
        self->step2(self->m, self->d);
        if (i + 1 < self->nsub) self->step1(self->m, self->d);
    }
    estimate(self, ncon);
    self->step1(self->m, self->d);
    memcpy(self->tau_prev, cmd, sizeof cmd);
    const double *qvel = self->v[V_QVEL];
    double speed_sq = 0.0;
    for (int j = 0; j < NV; j++) speed_sq += qvel[j] * qvel[j];
    if (!(speed_sq < self->diverged_speed_sq)) return PyLong_FromLong(STEP_DIVERGED);
    pack(self);
    return PyLong_FromLong(STEP_OK);
}

static PyObject *StepKernel_get_violations(StepKernel *self, void *closure) {
    return Py_BuildValue("(LL)", self->torque_violations, self->rate_violations);
}

static PyMethodDef StepKernel_methods[] = {
    {"reset", (PyCFunction)(void (*)(void))StepKernel_reset, METH_FASTCALL,
     "reset(tau_prev): episode start at rest; writes the packed state."},
    {"step", (PyCFunction)(void (*)(void))StepKernel_step, METH_FASTCALL,
     "step(tau, ncon) -> status (0 ok, 1 non-finite torque, 2 diverged joint speed)."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef StepKernel_getset[] = {
    {"violations", (getter)StepKernel_get_violations, NULL,
     "(torque, torque_rate): steps on which the magnitude / the rate was clipped.", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject StepKernelType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "skillspec.backends._franka_step.StepKernel",
    .tp_doc = "StepKernel(model, data, functions, views, ...): one control period of the simulated Franka.",
    .tp_basicsize = sizeof(StepKernel),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)StepKernel_init,
    .tp_dealloc = (destructor)StepKernel_dealloc,
    .tp_methods = StepKernel_methods,
    .tp_getset = StepKernel_getset,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_franka_step", "C kernel of MujocoFrankaBackend.step.", -1, NULL,
};

PyMODINIT_FUNC PyInit__franka_step(void) {
    PyObject *m = ss_module_with_type(&module, &StepKernelType, "StepKernel");
    if (!m) return NULL;
    PyObject *layout = Py_BuildValue("{s:(ii),s:(ii),s:(ii),s:(ii),s:(ii),s:(ii),s:(ii),s:(ii),s:(ii)}",
        "q", ST_Q, NV, "dq", ST_DQ, NV, "tau_J", ST_TAU_J, NV, "tau_cmd", ST_TAU_CMD, NV,
        "ee_position", ST_EE_POSITION, 3, "ee_rotation", ST_EE_ROTATION, 9, "ee_twist", ST_EE_TWIST, 6,
        "wrench_ext_hat", ST_WRENCH_EXT_HAT, 6, "contact_wrench_true", ST_CONTACT_WRENCH_TRUE, 6);
    if (!layout || PyModule_AddObject(m, "STATE_LAYOUT", layout) < 0) return NULL;
    if (PyModule_AddIntConstant(m, "STATE_SIZE", ST_SIZE) < 0) return NULL;
    return m;
}
