"""Analytical calculators of road-vehicle theory, one module per unit of the course.

=================  ==========================================================
module             what it holds
=================  ==========================================================
``resistance``     rolling resistance f = f0 + fv v², force and power vs speed
``aero``           aerodynamic drag, drag power and axle lift vs speed
``performance``    performance diagram, maximum speed, gradeability,
                   0-100 km/h acceleration, engine power and torque curves
``braking``        ideal braking-force distribution, installed distribution
                   (fixed or proportioning valve), lock order, adhesion
                   utilisation, braking efficiency, stopping distance
``lateral``        skid and rollover speeds on flat and banked curves, linear
                   bicycle model (understeer gradient, gains, frequency response)
``understeer``     the understeer gradient term by term: cornering, static and
                   roll camber, aligning moments, load transfer, tire
                   compliance, rolling resistance, tractive force
``roll``           roll stiffness (tires in series), roll gradient, lateral
                   load transfer
``vertical``       quarter car, pitch-bounce, ISO 8608 roads, ISO 2631-1
                   comfort, suspension predesign
``tire_theory``    tire characteristics of a vehicle's tires at its loads
``metrics``        the metrics of the standard maneuvers, computed from a
                   result's channels (step and frequency response, steady
                   circle, sine with dwell, fishhook, braking, split-μ)
=================  ==========================================================

Every calculator is a pure function of a :class:`vdlab.Vehicle` (or of plain
SI numbers) returning a frozen dataclass; figures are drawn separately by
:mod:`vdlab.plots.diagrams`. Bad input raises :class:`vdlab.errors.InputError`
naming the argument, the value and what was expected.
"""

from __future__ import annotations

from vdlab.checks import check_array, check_choice, check_nonnegative, check_positive

__all__ = ["check_positive", "check_nonnegative", "check_array", "check_choice"]
