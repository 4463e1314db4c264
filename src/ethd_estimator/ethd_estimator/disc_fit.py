"""
The finger disc fitted to one scan through the sensors' measurement model.

Unknowns theta = (c_x, c_y, r): the finger's centre in the ring frame and its radius. With the
model of :mod:`ethd_estimator.sensor_model`, a sensor i that reads d_i (not saturated) puts a
contour point on the ray k(i) it reads along, p_i = s_i + d_i u_ik(i) (the axis where the axis
meets the disc, else the nearest off-axis hit), and the fit minimises the weighted geometric
error

    E(theta) = sum_i w_i (|p_i - c| - r)^2 + sum_j w_c g_j(theta)^2,   w_i = 1 / sigma_d,i^2,

where g_j are the violated one-sided constraints:

- a **saturated** sensor j reads d <= d_band: the point q_j = (R_r - d_band) e_j must be in the
  disc, g_j = max(0, |q_j - c| - r);
- a sensor with **no return** sees nothing: each of its rays k must miss the disc within
  range, g_jk = max(0, r - |(c - s_j) x u_jk|) for a ray with 0 < (c - s_j) . u_jk < range;

with w_c the largest w_i. Sensors with a read error (count 0) are left out. Against the ring
(saturated sensors), :class:`DiscFitter` adds the prior (r - r_ref)^2 / sigma_r^2 of the radius
r_ref it learned from the scans clear of the ring.

**Seed**: the weighted algebraic (Kasa) circle through the unsaturated axis points
rho_i e_i, rho_i = R_r - d_i: minimise sum_i w_i (|p_i|^2 - alpha x_i - beta y_i - gamma)^2,
one 3 x 3 solve; c = (alpha, beta) / 2, r^2 = gamma + |c|^2. With the finger's axis readings
(a finger of 7.5 mm or more anywhere in the ring) it is already within a few micrometres.

**Gauss-Newton** from the seed: with G the 3 x m matrix of columns ((p_i - c) / |p_i - c|, 1)
and e_i = |p_i - c| - r, the step is (G W G^T) delta = G W e (the constraints add their rows
the same way), solved in closed form (Cramer), clipped to ``max_step``; it stops when the step
is under ``tol`` or after ``max_iter`` steps. A step that does not lower E (the contour
points switch rays and the one-sided constraints switch on and off, so E is not smooth: plain
Gauss-Newton can climb away from the solution) is halved, up to four times, from the last
accepted point; the fit stops when none of them lowers E. Without that, a 5 mm finger pressed
against the ring ended at E 10-30 times E at the true centre, 0.3-0.7 mm off. Against the
ring with the radius learned, a fit that still explains the scan badly (E above three times
the readings' count) is started once more, ``contact_probe`` further out from the ring
centre, and the lower E kept: E also jumps where a reading changes from the axis hit to an
off-axis ray, and a fit coming from the inner side can stop at such a jump (a 5 mm finger
pressed 2 mm between two sensors was fitted 0.66 mm inwards, every scan). The sums are
formed with numpy on the sensors (16 elements: a few calls each) and the 3 x 3 algebra in
plain Python, since at this size numpy's per-call overhead, not arithmetic, is the cost.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from ethd_estimator.centre import CentreEstimate
from ethd_estimator.sensor_model import Readings, RingGeometry

_NAN = CentreEstimate(math.nan, math.nan, math.nan, 0)
_HALVINGS = 4  # a step is halved at most this many times before the fit stops
#: E above this many times the readings' count (each weighted by 1 / sigma^2, so a fit that
#: explains the scan has E about the count): against the ring, start again further out
_PROBE_COST = 3.0


@dataclass(frozen=True)
class DiscFitSettings:
    """Iterations of the fit and the radius prior of :class:`DiscFitter` (SI units)."""

    max_iter: int = 8                 # Gauss-Newton steps at most
    tol: float = 1e-6                 # m, a shorter step ends the iterations
    max_step: float = 1e-3            # m, longest step
    radius_prior_std: float = 2e-5    # m, sigma_r of the learned radius in contact (0: none)
    radius_scans: int = 30            # scans clear of the ring the learned radius averages
    retry_residual: float = 3e-4      # m, a larger RMS error: fitted again from the last scan's
    contact_probe: float = 7e-4       # m, against the ring: a second start this far outward

    def __post_init__(self) -> None:
        """Validate."""
        if self.max_iter < 1 or self.radius_scans < 1:
            raise ValueError('max_iter and radius_scans must be >= 1')
        if self.tol <= 0.0 or self.max_step <= 0.0 or self.radius_prior_std < 0.0 \
                or not self.contact_probe >= 0.0:
            raise ValueError('tol and max_step must be > 0, radius_prior_std and '
                             'contact_probe >= 0')


class DiscFitter:
    """
    :func:`disc_fit` scan after scan, with the finger radius learned clear of the ring.

    A scan with no sensor saturated and none without return (the finger clear of the ring,
    its whole contour seen) updates the learned radius r_ref, the average of the last
    ``radius_scans`` such fits (first order: r_ref += (r - r_ref) / radius_scans). A scan with
    saturated sensors (the finger against the ring: its near side hidden, r and the centre's
    radial coordinate then barely told apart) is fitted with the prior residual
    (r - r_ref) / sigma_r added to E(theta); if its RMS geometric error then exceeds
    ``retry_residual`` (a poor Kasa seed: few unsaturated sensors, e.g. a 5 mm finger against
    the ring) it is done again from the last scan's solution and the lower E kept.
    """

    def __init__(self, settings: DiscFitSettings | None = None) -> None:
        """Create the fitter: no radius learned yet."""
        self.settings = settings or DiscFitSettings()
        self.radius = math.nan
        self.last: tuple[float, float, float] | None = None

    def fit(self, rd: Readings, geom: RingGeometry) -> CentreEstimate:
        """Fit one scan; learn from it when the finger is clear of the ring."""
        s = self.settings
        prior = None
        if rd.saturated and s.radius_prior_std > 0.0 and math.isfinite(self.radius):
            prior = (self.radius, 1.0 / (s.radius_prior_std * s.radius_prior_std))
        est, cost = fit_with_cost(rd, geom, s.max_iter, s.tol, s.max_step, prior)
        if prior is not None and self.last is not None and not est.residual <= s.retry_residual:
            again, cost_again = fit_with_cost(rd, geom, s.max_iter, s.tol, s.max_step, prior,
                                              self.last)
            if cost_again < cost:
                est, cost = again, cost_again
        if prior is not None and s.contact_probe > 0.0 and math.isfinite(est.radius) \
                and cost > _PROBE_COST * len(rd.points):
            est, cost = self._probe_outward(rd, geom, prior, est, cost)
        if math.isfinite(est.radius):
            self.last = (est.x, est.y, est.radius)
        if not rd.saturated and not rd.no_return and math.isfinite(est.radius):
            if math.isfinite(self.radius):
                self.radius += (est.radius - self.radius) / s.radius_scans
            else:
                self.radius = est.radius
        return est

    def _probe_outward(self, rd: Readings, geom: RingGeometry, prior: tuple[float, float],
                       est: CentreEstimate, cost: float) -> tuple[CentreEstimate, float]:
        """
        The fit started again ``contact_probe`` further out from the ring centre; the lower E.

        Against the ring E jumps where a reading changes from the axis hit to an off-axis ray;
        the fit, coming from the Kasa seed (pulled inwards by the covered side), can stop on
        the inner side of such a jump. Measured: a 5 mm finger pressed 2 mm between two
        sensors (11.25 degrees) was fitted 0.66 mm inwards of its centre, E 116 against 2.1 at
        the centre; started 0.7 mm further out, the fit reaches the centre.
        """
        s = self.settings
        norm = math.hypot(est.x, est.y)
        if norm == 0.0:
            return est, cost
        k = s.contact_probe / norm
        again, cost_again = fit_with_cost(rd, geom, s.max_iter, s.tol, s.max_step, prior,
                                          (est.x * (1.0 + k), est.y * (1.0 + k), prior[0]))
        return (again, cost_again) if cost_again < cost else (est, cost)


def solve3(a: list[list[float]], b: list[float]) -> tuple[float, float, float]:
    """Solve the 3 x 3 system a x = b by Cramer's rule (NaN when singular)."""
    (a11, a12, a13), (a21, a22, a23), (a31, a32, a33) = a
    b1, b2, b3 = b
    c11 = a22 * a33 - a23 * a32
    c12 = a23 * a31 - a21 * a33
    c13 = a21 * a32 - a22 * a31
    det = a11 * c11 + a12 * c12 + a13 * c13
    if det == 0.0 or not math.isfinite(det):
        return math.nan, math.nan, math.nan
    x1 = b1 * c11 + b2 * (a13 * a32 - a12 * a33) + b3 * (a12 * a23 - a13 * a22)
    x2 = b1 * c12 + b2 * (a11 * a33 - a13 * a31) + b3 * (a13 * a21 - a11 * a23)
    x3 = b1 * c13 + b2 * (a12 * a31 - a11 * a32) + b3 * (a11 * a22 - a12 * a21)
    return x1 / det, x2 / det, x3 / det


def disc_fit(rd: Readings, geom: RingGeometry, max_iter: int = 8, tol: float = 1e-6,
             max_step: float = 1e-3, radius_prior: tuple[float, float] | None = None,
             seed: tuple[float, float, float] | None = None) -> CentreEstimate:
    """
    Fit the finger disc to one scan's readings (see the module docstring for the equations).

    :param rd: the scan read by :class:`~ethd_estimator.sensor_model.ReadingModel`.
    :param geom: the sensors' geometry (the scan's angles).
    :param tol: m, stop when a Gauss-Newton step is shorter.
    :param max_step: m, longest Gauss-Newton step.
    :param radius_prior: (r_ref, 1 / sigma_r^2): adds the residual r - r_ref with that weight.
    :param seed: (c_x, c_y, r) to start from instead of the Kasa circle.
    :return: the centre and radius (m), the sensors used (with a distance or saturated) and
        the RMS geometric error of the unsaturated points (m) at the last iterate; NaN
        (``used`` set) with fewer than 3 unsaturated readings or no finite solution.
    """
    return fit_with_cost(rd, geom, max_iter, tol, max_step, radius_prior, seed)[0]


def fit_with_cost(rd: Readings, geom: RingGeometry, max_iter: int = 8, tol: float = 1e-6,
                  max_step: float = 1e-3, radius_prior: tuple[float, float] | None = None,
                  seed: tuple[float, float, float] | None = None
                  ) -> tuple[CentreEstimate, float]:
    """:func:`disc_fit` and E(theta) at the point it returns (inf when there is no fit)."""
    used = rd.used
    m = len(rd.points)
    if m < 3:
        return _NAN._replace(used=used), math.inf
    ring, e_dir = geom.ring_radius, geom.e
    # the axis points rho_i e_i and the weighted Kasa sums
    pts: list[tuple[int, float, float, float, float]] = []
    sw = sx = sy = sxx = sxy = syy = sz = sxz = syz = 0.0
    for i, d, w in rd.points:
        ex, ey = e_dir[i]
        x, y = (ring - d) * ex, (ring - d) * ey
        z = x * x + y * y
        wx, wy = w * x, w * y
        sw += w
        sx += wx
        sy += wy
        sxx += wx * x
        sxy += wx * y
        syy += wy * y
        sz += w * z
        sxz += wx * z
        syz += wy * z
        pts.append((i, d, w, x, y))
    if seed is None:
        alpha, beta, gamma = solve3([[sxx, sxy, sx], [sxy, syy, sy], [sx, sy, sw]],
                                    [sxz, syz, sz])
        cx, cy = 0.5 * alpha, 0.5 * beta
        r2 = gamma + cx * cx + cy * cy
        if not r2 > 0.0:
            return _NAN._replace(used=used), math.inf
        seed = (cx, cy, math.sqrt(r2))
    w_c = max(p[2] for p in pts)
    qr = ring - rd.band_distance     # saturated sensor j: (R_r - d_band) e_j lies in the disc
    qs = [(qr * e_dir[j][0], qr * e_dir[j][1]) for j in rd.saturated]

    def normal_equations(cx: float, cy: float, r: float
                         ) -> tuple[list[list[float]], list[float], float, float]:
        """G W G^T, G W e, E(theta) and the sum of e_i^2 at theta = (cx, cy, r)."""
        a11 = a12 = a13 = a22 = a23 = a33 = b1 = b2 = b3 = ee = cost = 0.0
        for i, d, w, x0, y0 in pts:
            ex, ey = e_dir[i]
            if abs(cx * ey - cy * ex) >= r:     # the axis misses the disc: an off-axis ray
                x, y = _off_axis_point(geom, i, d, cx, cy, r)
            else:
                x, y = x0, y0
            dx, dy = x - cx, y - cy
            dist = math.hypot(dx, dy)
            e = dist - r
            g1, g2 = dx / dist, dy / dist
            wg1, wg2 = w * g1, w * g2
            a11 += wg1 * g1
            a12 += wg1 * g2
            a13 += wg1
            a22 += wg2 * g2
            a23 += wg2
            a33 += w
            b1 += wg1 * e
            b2 += wg2 * e
            b3 += w * e
            ee += e * e
            cost += w * e * e
        a = [[a11, a12, a13], [a12, a22, a23], [a13, a23, a33]]
        b = [b1, b2, b3]
        for qx, qy in qs:
            vx, vy = qx - cx, qy - cy
            qd = math.hypot(vx, vy)
            if qd > r:
                cost += _add_row(a, b, vx / qd, vy / qd, 1.0, qd - r, w_c)
        if rd.no_return:
            cost += _no_return_rows(a, b, geom, rd.no_return, cx, cy, r, w_c)
        if radius_prior is not None:
            cost += _add_row(a, b, 0.0, 0.0, -1.0, r - radius_prior[0], radius_prior[1])
        return a, b, cost, ee

    # Gauss-Newton with backtracking: a step that raises E (the contour points switch rays and
    # the one-sided constraints switch on and off, so E is not smooth) is halved from the last
    # accepted point, up to ``_HALVINGS`` times; the accepted point with the lowest E is kept
    best = seed
    a, b, best_cost, best_ee = normal_equations(*seed)
    if not math.isfinite(best_cost):
        return _NAN._replace(used=used), math.inf
    for _ in range(max_iter):
        s1, s2, s3 = solve3(a, b)
        norm = math.sqrt(s1 * s1 + s2 * s2 + s3 * s3)
        if not math.isfinite(norm) or norm < tol:
            break
        k = min(1.0, max_step / norm)
        step = (s1 * k, s2 * k, s3 * k)
        scale = 1.0
        while True:
            trial = (best[0] + scale * step[0], best[1] + scale * step[1],
                     best[2] + scale * step[2])
            if trial[2] > 0.0:
                ta, tb, t_cost, t_ee = normal_equations(*trial)
                if t_cost <= best_cost:
                    break
            scale *= 0.5
            if scale < 0.5 ** _HALVINGS:
                trial = None
                break
        if trial is None:
            break
        best, best_cost, best_ee, a, b = trial, t_cost, t_ee, ta, tb
        if scale * norm * k < tol:
            break
    cx, cy, r = best
    return CentreEstimate(cx, cy, r, used, math.sqrt(best_ee / m)), best_cost


def _add_row(a: list[list[float]], b: list[float], g1: float, g2: float, g3: float,
             res: float, wt: float) -> float:
    """
    Add one residual's row (G column g, residual res, weight wt) to G W G^T and G W e.

    :return: its term of E, wt res^2.
    """
    col = (g1, g2, g3)
    for i in range(3):
        wi = wt * col[i]
        b[i] += wi * res
        row = a[i]
        for j in range(3):
            row[j] += wi * col[j]
    return wt * res * res


def _off_axis_point(geom: RingGeometry, i: int, d: float, cx: float, cy: float,
                    r: float) -> tuple[float, float]:
    """Sensor i's contour point on its nearest off-axis ray (the closest miss if none hits)."""
    sx, sy = geom.ring_radius * geom.e[i][0], geom.ring_radius * geom.e[i][1]
    wx, wy = sx - cx, sy - cy
    q = wx * wx + wy * wy - r * r
    best_t, best_u = math.inf, None
    near_disc, near_u = -math.inf, geom.rays[i][1]
    for ux, uy in geom.rays[i][1:]:
        b = wx * ux + wy * uy
        disc = b * b - q
        if disc < 0.0:
            if disc > near_disc:
                near_disc, near_u = disc, (ux, uy)
            continue
        t = 0.0 if q < 0.0 else -b - math.sqrt(disc)
        if 0.0 <= t < best_t:
            best_t, best_u = t, (ux, uy)
    ux, uy = best_u if best_u is not None else near_u
    return sx + d * ux, sy + d * uy


def _no_return_rows(a: list[list[float]], b: list[float], geom: RingGeometry,
                    no_return: list[int], cx: float, cy: float, r: float, wt: float) -> float:
    """Rows of the no-return sensors whose nearest ray in range meets the disc; their E."""
    rng = geom.optics.max_range
    cost = 0.0
    for j in no_return:
        vx, vy = cx - geom.ring_radius * geom.e[j][0], cy - geom.ring_radius * geom.e[j][1]
        best, row = r, None
        for ux, uy in geom.rays[j]:
            along = vx * ux + vy * uy
            perp = vx * uy - vy * ux
            if 0.0 < along < rng and abs(perp) < best:
                best, row = abs(perp), (ux, uy, perp)
        if row is not None:
            ux, uy, perp = row
            sg = 1.0 if perp >= 0.0 else -1.0
            cost += _add_row(a, b, sg * uy, -sg * ux, -1.0, r - best, wt)
    return cost
