"""Robot hands for grasp planning: the model (:mod:`.model`), its automatic set-up (:mod:`.setup`) and a
report of what was derived (:mod:`.describe`)."""

from .model import BUNDLED_HANDS, PRIMITIVE_KINDS, Hand, HandConfig
from .setup import ROLE_CLOSE, ROLE_LOCKED, ROLE_SPREAD

__all__ = ["Hand", "HandConfig", "BUNDLED_HANDS", "PRIMITIVE_KINDS", "ROLE_CLOSE", "ROLE_SPREAD", "ROLE_LOCKED"]
