# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
"""The compiled loop of :meth:`HumanDriver.step <takeover.driver.human.HumanDriver.step>`.

The driver's law is not here: both loops step the same :class:`~takeover.driver.core.DriverCore`
(``core.py``, compiled from its one source). This is the plumbing ``human.py`` does in Python: the
observation in, the visual angles of the preview points on the road (``steering.PreviewPoints``,
here on the compiled road), the period's normal draw, the hands' impedance out.
``tests/sim/test_fast_equivalence.py`` holds the two loops to the cross-machine tolerance.

Built by :meth:`HumanDriver.fast_kernel` after ``reset``: the reaction times, the felt stiffness
and the random stream come from the Python driver, so both see the same run. The normal draws of
``step`` (one per period) are drawn at once, which gives the same numbers as one draw per period.
"""

from libc.math cimport sin, cos, atan2, isfinite, INFINITY

from takeover.driver.core cimport DriverCore
from takeover.road._path cimport FastPath
from takeover.sim._loop cimport DriverKernel, DriverObs, DriverOut

__all__ = ["HumanKernel"]

# core.ON_PHONE, EYES_ON, HANDS_ON
cdef enum:
    ON_PHONE = 0
    EYES_ON = 1
    HANDS_ON = 2


cdef class HumanKernel(DriverKernel):
    """One :class:`HumanDriver` run, stepped in C (see the module docstring)."""

    cdef DriverCore core
    cdef bint settled
    cdef double near_m, far_m
    cdef FastPath road
    cdef double[::1] xi
    cdef Py_ssize_t n_xi, i_xi

    def __init__(self, DriverCore core, bint settled, preview, scenario_path, double[::1] normals):
        from takeover.driver import core as law

        if (law.ON_PHONE, law.EYES_ON, law.HANDS_ON) != (ON_PHONE, EYES_ON, HANDS_ON):
            raise RuntimeError("HumanKernel: core's step codes changed")
        self.core, self.settled = core, settled
        self.near_m, self.far_m = preview.near_m, preview.far_m
        self.road = FastPath(scenario_path)
        self.xi, self.n_xi, self.i_xi = normals, normals.shape[0], 0

    cdef void angles(self, DriverObs* o, double* near, double* far) noexcept:
        # PreviewPoints.angles(x, y, psi, lane_offset_m=0.0, station_m)
        cdef double st = o.path_station_m, px0, py0, px1, py1, dx, dy, c, sn
        if not isfinite(st):
            self.road.project_c(o.x_global_m, o.y_global_m, o.psi_rad)
            st = self.road.p_station
        px0, py0 = self.road.interp_c(st + self.near_m, 0), self.road.interp_c(st + self.near_m, 1)
        px1, py1 = self.road.interp_c(st + self.far_m, 0), self.road.interp_c(st + self.far_m, 1)
        c, sn = cos(o.psi_rad), sin(o.psi_rad)   # the lane offset is 0: px, py stay the path's points
        dx, dy = px0 - o.x_global_m, py0 - o.y_global_m
        near[0] = atan2(-sn * dx + c * dy, c * dx + sn * dy)
        dx, dy = px1 - o.x_global_m, py1 - o.y_global_m
        far[0] = atan2(-sn * dx + c * dy, c * dx + sn * dy)

    cdef int step(self, DriverObs* o, DriverOut* a) except -1:
        """HumanDriver.step."""
        cdef double xi, t_tor, near = 0.0, far = 0.0
        cdef int what
        cdef DriverCore core = self.core
        if self.i_xi >= self.n_xi:
            raise IndexError("HumanKernel: more periods than normals drawn")
        xi = self.xi[self.i_xi]
        self.i_xi += 1
        t_tor = -INFINITY if self.settled else o.tor_time_s
        if core.looking(o.t_s, t_tor):
            self.angles(o, &near, &far)
        what = core.step(o.t_s, t_tor, o.dt_s, near, far, o.sw_angle_rad, o.torque_haptic_Nm, o.torque_driver_Nm, xi)
        a.stiffness = a.damping = a.inertia = a.angle_eq = a.torque_active = 0.0
        if what == ON_PHONE:
            a.hands_on = a.attention_high = False
            a.hands_code = a.attention_code = 0
            return 0
        if what == EYES_ON:
            a.hands_on, a.attention_high = False, True
            a.hands_code, a.attention_code = 0, 1
            return 0
        a.stiffness, a.damping, a.inertia = core.hand_stiffness, core.hand_damping, core.hand_inertia
        a.angle_eq, a.torque_active = core.angle_eq, core.torque_active
        a.hands_on = a.attention_high = True
        a.hands_code = a.attention_code = 1
        return 0
