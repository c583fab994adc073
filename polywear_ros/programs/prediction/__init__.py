"""The OOR prediction program (seed chapter 3): wear accumulation, profile update, loop, studies."""
