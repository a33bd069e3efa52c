"""Specific heats of the materials the thermal nodes are made of, near room temperature.

A node's heat capacity is ``mass_kg x specific heat``. The values are at 20-25 degC; over the
nodes' range (-20 to +60 degC) aluminium's c_p changes by about +-4 % (the Debye curve is
already flat there), which is inside the uncertainty of the masses themselves.
"""

from __future__ import annotations

__all__ = ["SPECIFIC_HEAT_J_PER_KG_K", "MATERIAL_SOURCES", "MATERIALS", "specific_heat_J_per_kg_K"]

#: Specific heat at ~25 degC [J/(kg K)].
SPECIFIC_HEAT_J_PER_KG_K: dict[str, float] = {
    "aluminium_6061": 896.0,
    "aluminium_7075": 960.0,
    "copper": 385.0,
    "titanium_ti6al4v": 526.3,
    "stainless_304": 500.0,
    "lithium_niobate": 628.0,
}

#: Where each value comes from.
MATERIAL_SOURCES: dict[str, str] = {
    "aluminium_6061": "ASM Aerospace Specification Metals, Aluminum 6061-T6 data sheet (MatWeb): 0.896 J/(g K)",
    "aluminium_7075": "ASM Aerospace Specification Metals, Aluminum 7075-T6 data sheet (MatWeb): 0.960 J/(g K)",
    "copper": "CRC Handbook of Chemistry and Physics (Cu, 25 degC): 0.385 J/(g K)",
    "titanium_ti6al4v": "ASM Aerospace Specification Metals, Titanium Ti-6Al-4V data sheet (MatWeb): 0.5263 J/(g K)",
    "stainless_304": "ASM Aerospace Specification Metals, AISI 304 data sheet (MatWeb): 0.500 J/(g K)",
    "lithium_niobate": "Weis & Gaylord, Appl. Phys. A 37, 191 (1985), Table of physical properties: 0.628 J/(g K)",
}

#: The accepted material names.
MATERIALS = tuple(SPECIFIC_HEAT_J_PER_KG_K)


def specific_heat_J_per_kg_K(material: str) -> float:
    """The specific heat of a named material [J/(kg K)]."""
    try:
        return SPECIFIC_HEAT_J_PER_KG_K[material]
    except KeyError:
        raise ValueError(f"unknown material {material!r}; known: {', '.join(MATERIALS)}") from None
