"""The quantum downlink: Gaussian beam, atmosphere, sky background, detectors (pure functions, numpy only).

:mod:`.beam` (diffraction, clipping, pointing, receiver aperture), :mod:`.atmosphere` (air mass
and zenith transmittance), :mod:`.background` (the sky by day and night), :mod:`.downlink` (one
arm per station and time step), :mod:`.config` (the ``link:`` section).
"""
