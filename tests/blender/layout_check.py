# SPDX-License-Identifier: GPL-3.0-or-later
"""Which texts of a panel Blender would cut off ("Band Ri...") at a region's width, through the UI API.

Python cannot read the widths Blender gives its buttons, so a panel's draw() runs against `Recorder`, a stand-in
for UILayout that records every text with the width Blender's layout would give it: rows share their width equally,
splits by their factor, `use_property_split` puts a property's label in the left 40 % (a checkbox's text in the
right 60 %), boxes indent. Texts are measured with blf in the interface font at the interface scale.
The margins are Blender's (interface_layout.cc, interface_widgets.cc): `truncated` finds the labels Blender 3.4
cut off at its default sidebar width ("Band Rings", "Reinitialise Every", "Keep Segments", "Curve Thickness",
"Live Preview" with property decorators) and keeps those it shows whole ("Max Steps", "Balloon").
"""
import blf
import bpy

SPLIT = 0.4  # UI_ITEM_PROP_SEP_DIVIDE


class Metrics:
    def __init__(self, context):
        from segrefine import ui
        self.unit = ui.use_interface_font(context)  # UI_UNIT_X

    def text(self, text):
        return blf.dimensions(0, text)[0]


class Recorder:
    """Records (text, available width, what) for every item drawn into it."""

    def __init__(self, width, metrics, items, split=False, decorate=True):
        self._width = width
        self._metrics = metrics
        self._items = items
        self._pending = []  # ("item", entry) and ("child", Recorder) in the order they were drawn
        self._heading = ""
        self.use_property_split = split
        self.use_property_decorate = decorate
        self.alignment = 'EXPAND'
        self.active = self.enabled = True
        self.scale_x = self.scale_y = 1.0

    # Sub-layouts: their widths are settled when the parent's items are known (see `_child_width`).
    def _child(self, heading=""):
        child = Recorder(0, self._metrics, self._items, self.use_property_split, self.use_property_decorate)
        child._heading = heading
        self._pending.append(("child", child))
        return child

    def row(self, align=False, heading="", **_):
        return self._child(heading=heading)._as("row")

    def column(self, align=False, heading="", **_):
        return self._child(heading=heading)._as("column")

    def box(self):
        return self._child()._as("box")

    def split(self, factor=0.0, align=False):
        return self._child()._as("split", factor)

    def _as(self, kind, factor=0.0):
        self._kind, self._factor = kind, factor
        return self

    def separator(self, **_):
        pass

    def progress(self, **_):
        pass

    def label(self, text="", icon='NONE', **_):
        self._item(text, icon != 'NONE', "label")

    def operator(self, idname, text=None, icon='NONE', **_):
        if text is None:
            category, name = idname.split(".")
            text = getattr(bpy.types, "%s_OT_%s" % (category.upper(), name)).bl_label
        self._item(text, icon != 'NONE', "button")
        return _Anything()

    def prop(self, data, name, text=None, icon='NONE', **_):
        rna = data.bl_rna.properties[name]
        text = rna.name if text is None else text
        kind = "checkbox" if rna.type == 'BOOLEAN' and not getattr(rna, "is_array", False) else rna.type.lower()
        self._item(text, icon != 'NONE', kind, value=_enum_name(data, rna) if rna.type == 'ENUM' else "")

    def prop_search(self, data, name, search_data, search_name, text=None, **_):
        self.prop(data, name, text=text)

    def template_ID(self, data, name, **_):
        pass

    def _item(self, text, icon, kind, value=""):
        self._pending.append(("item", (text, icon, kind, value, self.use_property_split,
                                       self.use_property_decorate)))

    def settle(self, width):
        """Give this layout `width` pixels and record its items' texts with the width each gets."""
        unit = self._metrics.unit
        kind = getattr(self, "_kind", "column")
        if kind == "box":
            width -= unit
        entries = self._pending
        # A row shares its width among its items and sub-layouts, a split by its factor.
        if kind == "row":
            shares = [width / max(1, len(entries))] * len(entries)
        elif kind == "split":
            first = width * (self._factor or 0.5)
            shares = [first] + [(width - first) / max(1, len(entries) - 1)] * (len(entries) - 1)
        else:
            shares = [width] * len(entries)
        for (what, entry), share in zip(entries, shares):
            if what == "child":
                if entry._heading and entry.use_property_split:
                    self._items.append((entry._heading, SPLIT * share - 0.8 * unit, "heading"))
                entry.settle(share)
            else:
                self._record(entry, share)

    def _record(self, entry, width):
        text, icon, kind, value, split, decorate = entry
        unit = self._metrics.unit
        if split and decorate and kind not in ("label", "button"):
            width -= unit  # the decorator column (keyframe dots)
        margin = 0.8 * unit  # text margins of a widget, both sides
        icon_width = unit if icon else 0
        if kind in ("label", "button"):
            self._items.append((text, width - margin - icon_width, kind))
        elif split:
            label, field = SPLIT * width, (1 - SPLIT) * width
            if kind == "checkbox":
                self._items.append((text, field - 1.6 * unit, kind))
            else:
                if text:  # right-aligned beside its field: one margin
                    self._items.append((text, label - margin / 2, "label of " + kind))
                if value:
                    self._items.append((value, field - margin - unit, "value of " + kind))
        elif kind == "checkbox":
            self._items.append((text, width - 1.6 * unit, kind))
        elif value:
            self._items.append((value, width - margin - unit, "value of " + kind))
        elif text:
            self._items.append((text + ": 0.000", width - margin, kind))


class _Anything:
    """What layout.operator returns: its properties may be set."""

    def __setattr__(self, name, value):
        pass


def _enum_name(data, rna):
    value = getattr(data, rna.identifier)
    return next((item.name for item in rna.enum_items if item.identifier == value), "")


def _record_text(metrics, items):
    return [(text, metrics.text(text), available, what) for text, available, what in items
            if text and metrics.text(text) > available]


def truncated(panel_class, context, width):
    """[(text, needed, available, what)] for every text of `panel_class` that Blender would cut off in a sidebar
    `width` pixels wide (the region's width: its tab column and the panel's margins are taken off)."""
    metrics = Metrics(context)
    items = []
    layout = Recorder(0, metrics, items)
    stand = type("Stand", (), {})()
    stand.layout = layout
    panel_class.draw(stand, context)
    layout.settle(width - 2 * metrics.unit)
    return _record_text(metrics, items)


# Blender 3.4.1's sidebar at its default width, a split layout with decorators: (text, kind, cut off).
SEEN_IN_BLENDER_34 = (("Band Rings", "int", True), ("Reinitialise Every", "int", True),
                      ("Curve Thickness", "float", True), ("Keep Segments", "checkbox", True),
                      ("Live Preview", "checkbox", True), ("Max Steps", "int", False), ("Balloon", "float", False),
                      ("Gamma", "float", False), ("Scheme", "enum", False))


def disagreements(context, width):
    """The texts of SEEN_IN_BLENDER_34 for which the model says otherwise than Blender 3.4.1 showed."""
    metrics = Metrics(context)
    layout = Recorder(0, metrics, [])
    found = []
    for text, kind, cut in SEEN_IN_BLENDER_34:
        items = []
        layout._items = items
        layout._record((text, False, kind, "", True, True), width - 2 * metrics.unit)
        if bool(_record_text(metrics, items)) != cut:
            found.append(text)
    return found
