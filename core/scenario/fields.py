"""Where each Scenario field is set in the wizard, for messages that send the user there.

Every error on a study's settings names the page and field that set it ("Model > Periods >
Training period (estimation.period): ..."), so a user of the wizard knows where to go and a user
of the JSON file which field to change.
"""

from __future__ import annotations

#: The wizard page and field that set each Scenario field, for messages ("Page > Field").
PAGE_FIELDS = {
    "weather.source": "Site and weather > Weather file",
    "site": "Site and weather > Site",
    "system.zones": "Building data > Zones",
    "system.source": "Emulator > System",
    "loads.zone_areas": "Building data > Zones > Floor area",
    "model.template": "Model > Template",
    "model.source": "Model > Modelica file",
    "model.zones": "Model > Zones",
    "estimation.period": "Model > Periods > Training period",
    "estimation.outputs": "Model > Fitted outputs",
    "validation.period": "Model > Periods > Validation period",
    "control.period": "Control > Problem > Control period",
    "control.prices": "Building data > Prices",
    "control.comfort": "Building data > Comfort",
    "control.problem": "Control > Problem",
    "sources.measured": "Building data > Measured data",
}


def where(field: str) -> str:
    """``"Page > Field (field.path)"`` for a Scenario field (its longest known prefix)."""
    parts = field.split(".")
    for n in range(len(parts), 0, -1):
        label = PAGE_FIELDS.get(".".join(parts[:n]))
        if label:
            # a file is named by its page alone: its source name is the study's, not the user's
            return label if field.startswith("sources.") else f"{label} ({field})"
    return field


__all__ = ["PAGE_FIELDS", "where"]
