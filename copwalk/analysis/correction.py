"""How the post-impact correction (control.correction, control.blend; copwalk.core.correction) is
reported: the same words in every command's text and JSON, and nothing at the default ("none"), so
every existing output stays as it was."""

from __future__ import annotations

import yaml

from copwalk.config import Config


def correction_of(source: "Config | str") -> tuple[str, float]:
    """(control.correction, control.blend) of a Config or of a result's stored config YAML (whose
    canonical form leaves both out at their defaults)."""
    if isinstance(source, Config):
        return source.control.correction, float(source.control.blend)
    control = (yaml.safe_load(source) or {}).get("control") or {} if source else {}
    return str(control.get("correction", "none")), float(control.get("blend", 0.5))


def correction_summary(source: "Config | str") -> dict:
    """{"correction": kind, "blend": s_c} for the JSON summaries; {} without a correction."""
    kind, blend = correction_of(source)
    return {} if kind == "none" else {"correction": kind, "blend": blend}


def correction_text(source: "Config | str") -> str | None:
    """One line for the text outputs; None without a correction."""
    kind, blend = correction_of(source)
    if kind == "none":
        return None
    return (f"{kind}: after each impact the reference is q^d + q_c, through the post-impact state and its "
            f"velocity at s = 0, back on q^d with two derivatives at s_c = {blend:g}")


def section_problem(cfg: Config) -> str | None:
    """Why the MFPT chain cannot take this config's correction (None if it can): its states are on the
    nominal path at the mid-step section only if the correction has blended out by then."""
    kind, blend = correction_of(cfg)
    if kind != "none" and blend > cfg.mfpt.section:
        return (f"control.blend = {blend:g} is beyond mfpt.section = {cfg.mfpt.section:g}: the chain's states at the "
                f"section would be off the nominal path (the correction has not blended out); use control.blend <= "
                f"mfpt.section")
    return None
