"""The leaf spring's material: isotropic linear elastic, as the beam models need.

3D-printed PLA is not isotropic (its modulus depends on the print orientation, parameters.md:
E about 2.0-3.5 GPa), so the defaults are one chosen point inside the documented range, not a
measurement; a design file can override every value.
"""

from __future__ import annotations

from dataclasses import dataclass

# CHOSEN within the documented PLA ranges (parameters.md, "Common values"): E 2.0-3.5 GPa,
# Poisson's ratio about 0.35, density about 1240 kg/m^3. With E = 2.5 GPa, G = E / (2 (1 + nu))
# = 0.926 GPa, a little under the 1.1-1.3 GPa quoted there (which goes with the stiffer end of E).
PLA_YOUNGS_MODULUS_PA = 2.5e9
PLA_POISSON_RATIO = 0.35
PLA_DENSITY_KG_M3 = 1240.0


@dataclass(frozen=True)
class Material:
    """Elastic constants and density; ``shear_modulus_pa`` is kept explicit because printed
    parts are anisotropic and a measured G need not equal E / (2 (1 + nu))."""

    youngs_modulus_pa: float
    shear_modulus_pa: float
    density_kg_m3: float
    name: str = "material"

    def __post_init__(self) -> None:
        for field in ("youngs_modulus_pa", "shear_modulus_pa", "density_kg_m3"):
            value = getattr(self, field)
            if not value > 0:
                raise ValueError(f"{field}: must be positive, got {value}")

    @classmethod
    def isotropic(
        cls, youngs_modulus_pa: float, poisson_ratio: float, density_kg_m3: float, name: str
    ) -> Material:
        """G from E and nu, as for an isotropic solid."""
        if not -1.0 < poisson_ratio < 0.5:
            raise ValueError(f"poisson_ratio: must be in (-1, 0.5), got {poisson_ratio}")
        shear = youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio))
        return cls(youngs_modulus_pa, shear, density_kg_m3, name)


PLA = Material.isotropic(PLA_YOUNGS_MODULUS_PA, PLA_POISSON_RATIO, PLA_DENSITY_KG_M3, "PLA")
