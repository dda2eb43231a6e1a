# SPDX-License-Identifier: GPL-3.0-or-later
"""What a run did to one object, in the user's terms (no bpy): the summary the results box shows, the result line and
the warnings the operator reports.

A summary is a plain dict (it is stored as JSON on the output curve object): segments before and after, the
segments that vanished, split or merged named by the user's labels, the depth up to which a segment may vanish,
whether a growing balloon lost the region it was to grow, the boundary length before and after (world space), how
the run ended and what to do about it, the wall time and which mesh was refined.
"""

TOPOLOGY_EVENTS = ("vanished", "split", "merged")
# The balloon nu grows a region only where its boundary's curvature is below nu (Eq. 4: the front moves at
# g (nu - curvature)), in world units: a small seed shrinks away under a weak balloon.
BALLOON_ADVICE = ("the balloon grows a region only where its boundary bends less than Balloon (a disc of radius r "
                  "needs more than 1/r): raise Balloon")


def stopped_at_cap(report):
    """True when the run ended at the step cap: its boundaries were still moving."""
    return report.get("reason") == "step cap"


def outcome(report):
    """(converged, what happened, what to do or ""), from the core's report."""
    steps = report.get("steps", 0)
    if report.get("max_steps") == 0:
        return False, "No flow (Max Steps is 0)", "Set Max Steps to Automatic to refine"
    if stopped_at_cap(report):
        return False, "Stopped at the step cap (%d steps)" % steps, \
            "The boundaries were still moving: raise Max Steps (or set it to Automatic) and run again"
    if report.get("converged"):
        return True, "Converged in %d steps" % steps, ""
    reason = report.get("reason") or "stopped"
    return False, "%s after %d steps" % (reason[:1].upper() + reason[1:], steps), ""


def summarise(report, labels_before, labels_after, names=None, mesh="", keep_segments=False, balloon=0.0,
              triangles=0):
    """The summary of a run: `report` the core's (user label values), `labels_before`/`labels_after` the segment
    labels present before and after (-1 = unlabelled is no segment), `names` the user's name of each label (default:
    the number), `mesh` which mesh was refined (mesh_input.mesh_description), `balloon` the run's, `triangles` how
    many the core was given (it refines more where the mesh is too coarse for its segments)."""
    names = names or {}

    def named(labels):
        return [names.get(int(label), str(int(label))) for label in sorted({int(label) for label in labels})]

    converged, ended, advice = outcome(report)
    summary = {
        "segments_before": len({int(label) for label in labels_before if label >= 0}),
        "segments_after": len({int(label) for label in labels_after if label >= 0}),
        "length_before": float(report.get("boundary_length_before", 0.0)),
        "length_after": float(report.get("curve_length", 0.0)),
        "converged": converged, "steps": int(report.get("steps", 0)), "ended": ended, "advice": advice,
        "seconds": float(report.get("wall_seconds", 0.0)), "mesh": mesh,
        "loose_vertices": int(report.get("loose_vertices", 0)), "keep_segments": bool(keep_segments),
        "vanishing_depth": float(report.get("search", {}).get("vanishing_depth", 0.0)),
        "working_faces": int(report.get("working_faces", 0)) if report.get("working_faces", 0) > triangles > 0 else 0,
    }
    # The unlabelled rest (-1) is no segment: the balloon growing the segments over all of it is what it is for.
    for kind in TOPOLOGY_EVENTS:
        summary[kind] = named(e["label"] for e in report.get("events", ())
                              if e.get("kind") == kind and e.get("label", 0) >= 0)
    summary["unlabelled_taken"] = any(e.get("kind") == "vanished" and e.get("label", 0) < 0
                                      for e in report.get("events", ()))
    # A region the growing balloon was to grow into the unlabelled rest vanished instead.
    summary["balloon_too_weak"] = bool(balloon > 0 and summary["vanished"] and min(labels_before, default=0) < 0)
    summary["warnings"] = _warnings(summary)
    return summary


def _warnings(summary):
    warnings = []
    if summary["advice"]:
        warnings.append("%s: %s" % (summary["ended"], summary["advice"]))
    if summary["vanished"] and not summary["keep_segments"]:
        size = "a segment at most %.3g deep may; " % summary["vanishing_depth"] if summary["vanishing_depth"] else ""
        warnings.append("segment%s %s vanished (%sturn on Keep Segments to keep every segment)"
                        % ("s" if len(summary["vanished"]) > 1 else "", ", ".join(summary["vanished"]), size))
    if summary.get("balloon_too_weak"):
        warnings.append(BALLOON_ADVICE)
    if summary["loose_vertices"]:
        warnings.append("%d loose vertices were left out (they get no label)" % summary["loose_vertices"])
    return warnings


def rows(summary):
    """The results box: (text, icon) rows, what to do included."""
    out = [("Segments: %d \u2192 %d" % (summary["segments_before"], summary["segments_after"]), 'NONE')]
    for kind in TOPOLOGY_EVENTS:
        if summary[kind]:
            out.append(("%s: %s" % (kind.capitalize(), ", ".join(summary[kind])),
                        'ERROR' if kind == "vanished" else 'NONE'))
    if summary["vanished"] and not summary["keep_segments"]:
        out.append(("Flow \u203a Keep All keeps every segment", 'INFO'))
    if summary.get("balloon_too_weak"):
        out.append(("Raise Balloon: it grows a region only where the boundary bends less than Balloon", 'INFO'))
    if summary.get("unlabelled_taken"):
        out.append(("The segments took all of the unlabelled region", 'NONE'))
    out.append(("Boundary: %.4g \u2192 %.4g" % (summary["length_before"], summary["length_after"]), 'NONE'))
    out.append(("%s, %.3g s" % (summary["ended"], summary["seconds"]),
                'CHECKMARK' if summary["converged"] else 'ERROR'))
    if summary["advice"]:
        out.append((summary["advice"], 'INFO'))
    out.append(("Mesh: %s, lengths in world space" % summary["mesh"], 'NONE'))
    if summary.get("working_faces"):
        out.append(("Too coarse for its segments: refined on %d faces" % summary["working_faces"], 'INFO'))
    if summary["loose_vertices"]:
        out.append(("%d loose vertices left out" % summary["loose_vertices"], 'INFO'))
    return out


def line(name, summary):
    """The one-line result message of a run."""
    parts = ["%s: %s" % (name, summary["ended"][:1].lower() + summary["ended"][1:])]
    if summary["advice"]:
        parts.append(summary["advice"][:1].lower() + summary["advice"][1:])
    for kind in TOPOLOGY_EVENTS:
        if summary[kind]:
            parts.append("segment%s %s %s" % ("s" if len(summary[kind]) > 1 else "", " ".join(summary[kind]), kind))
    if summary.get("unlabelled_taken"):
        parts.append("unlabelled region taken")
    parts.append("segments %d -> %d" % (summary["segments_before"], summary["segments_after"]))
    parts.append("length %.4g -> %.4g" % (summary["length_before"], summary["length_after"]))
    parts.append("%.2f s" % summary["seconds"])
    parts.append(summary["mesh"])
    if summary.get("working_faces"):
        parts.append("refined on %d faces (too coarse for its segments)" % summary["working_faces"])
    return ", ".join(parts)


def report_level(summaries):
    """The level of the operator's result message: a run that stopped before it settled is a warning."""
    return 'WARNING' if any(not s["converged"] for s in summaries) else 'INFO'
