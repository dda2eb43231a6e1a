# SPDX-License-Identifier: GPL-3.0-or-later
"""Background refinement from the command line:

    blender -b scene.blend --python <add-on dir>/cli.py -- --object NAME [--object NAME2] [--collection C]
        [--source SOURCE] [--attribute A] [--vertex-group G] [--curve CURVE] [--mesh EVALUATED|BASE]
        [--colour-source NONE|ATTRIBUTE|IMAGE] [--colour-attribute A] [--image NAME]
        [--criterion C] [--scheme S] [--band K] [--reinit K] [--max-steps N] [--gamma G] [--balloon NU]
        [--keep-segments] [--thickness PERCENT] [--auto-segment K] --save OUT.blend | --report OUT.json

The refine options have the names, spellings and defaults of the core's command line (`segrefine refine`): they
come from the core's options schema (options.py), and `--help` lists their allowed values.
Writes the same outputs as the panel (see outputs.py). Exit code 0 on success, 2 on bad input (or when nothing
would be saved) with a one-line reason on stderr. The add-on does not need to be installed or enabled: this file
imports its own package.
"""
import argparse
import importlib
import json
import os
import sys

import bpy


def _package():
    if __package__:
        return importlib.import_module(__package__)
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, os.path.dirname(here))
    return importlib.import_module(os.path.basename(here))


def _identifiers(items):
    return [item[0] for item in items]


def _upper_choice(text):
    return text.upper().replace("-", "_")


def add_refine_options(parser, package):
    """The refine options the add-on offers, each with the core's flag, help, default and allowed values."""
    group = parser.add_argument_group("refine options (as the core's command line; defaults: the core's)")
    for name, option in package.options.panel_schema().items():
        text = "%s (default %s)" % (option["help"], _default_text(option))
        if option["requirement"]:
            text += "; must %s" % option["requirement"]
        if option["type"] == "bool":
            group.add_argument(option["flag"], dest=name, action="store_true", default=None, help=text)
        elif option["type"] == "str":
            # The values the add-on offers, in every spelling the core accepts.
            offered = package.options.offered_values(option)
            accepted = [value for value in option["spellings"] if package.options.canonical(option, value) in offered]
            group.add_argument(option["flag"], dest=name, choices=accepted, metavar="{%s}" % ",".join(offered),
                               help=text)
        else:
            group.add_argument(option["flag"], dest=name, type=int if option["type"] == "int" else float,
                               metavar="N" if option["type"] == "int" else "X", help=text)


def _default_text(option):
    default = option["default"]
    if option["automatic"] is not None and default == option["automatic"]:
        return "%s = automatic" % default
    return str(default).lower() if isinstance(default, bool) else str(default)


def parse_arguments(argv, package):
    parser = argparse.ArgumentParser(prog="blender -b FILE --python cli.py --", description=__doc__.split("\n")[0])
    parser.add_argument("--object", action="append", default=[], help="mesh object to refine (repeatable)")
    parser.add_argument("--collection", action="append", default=[], help="refine every mesh in this collection")
    parser.add_argument("--source", type=_upper_choice, default="FACE_MAPS",
                        choices=_identifiers(package.label_input.SEGMENTATION_SOURCES),
                        help="where the initial segmentation comes from (default FACE_MAPS)")
    parser.add_argument("--attribute", default="", help="INT or BOOLEAN face attribute (source ATTRIBUTE)")
    parser.add_argument("--vertex-group", default="", help="vertex group (source VERTEX_GROUP)")
    parser.add_argument("--curve", default="", help="closed curve object drawing the initial region (source CURVE; "
                                                    "--curve alone implies it)")
    parser.add_argument("--mesh", type=_upper_choice, default="EVALUATED",
                        choices=_identifiers(package.mesh_input.MESH_SOURCES),
                        help="refine the evaluated mesh (modifiers applied, the default) or the base mesh")
    parser.add_argument("--colour-source", type=_upper_choice, default="NONE",
                        choices=_identifiers(package.colour_input.COLOUR_SOURCES), help="colours (default NONE)")
    parser.add_argument("--colour-attribute", default="", help="colour attribute (colour source ATTRIBUTE)")
    parser.add_argument("--image", default="", help="image datablock (colour source IMAGE)")
    add_refine_options(parser, package)
    parser.add_argument("--thickness", type=float, metavar="PERCENT",
                        help="curve radius in percent of the object's bounding-box diagonal (default 0.4)")
    parser.add_argument("--auto-segment", type=int, metavar="K",
                        help="segment each object automatically into K SDF clusters first (closed meshes; the "
                             "source becomes that attribute)")
    output = parser.add_argument_group("outputs (at least one: a run that saves nothing is refused)")
    output.add_argument("--save", help="save the .blend with the outputs here")
    output.add_argument("--report", help="write each object's report and results as JSON here")
    arguments = parser.parse_args(argv)
    if not (arguments.save or arguments.report):
        parser.exit(2, "segrefine: error: nothing would be saved: give --save OUT.blend and/or --report OUT.json\n")
    return arguments


def settings_from(arguments, package):
    settings = package.properties.default_settings()
    source = 'CURVE' if arguments.curve and arguments.source == "FACE_MAPS" else arguments.source
    settings.update(segmentation_source=source, attribute_name=arguments.attribute,
                    vertex_group=arguments.vertex_group, colour_source=arguments.colour_source,
                    colour_attribute=arguments.colour_attribute, mesh_source=arguments.mesh)
    given = {name: getattr(arguments, name) for name in package.options.PANEL_OPTIONS
             if getattr(arguments, name) is not None}
    for name, value in package.options.validate_options(given).items():
        if name in given:
            settings[name] = value.upper() if isinstance(value, str) else value
    if arguments.thickness is not None:
        settings["curve_thickness"] = arguments.thickness
    settings["image"] = _datablock(bpy.data.images, arguments.image, "image")
    settings["region_curve"] = _datablock(bpy.data.objects, arguments.curve, "object")
    return settings


def _datablock(collection, name, kind):
    if not name:
        return None
    if name not in collection:
        raise ValueError("no %s named %r in this file" % (kind, name))
    return collection[name]


def target_objects(arguments):
    objects = []
    for name in arguments.object:
        objects.append(_datablock(bpy.data.objects, name, "object"))
    for name in arguments.collection:
        collection = _datablock(bpy.data.collections, name, "collection")
        objects.extend(obj for obj in collection.all_objects if obj.type == 'MESH' and obj not in objects)
    if not objects:
        raise ValueError("name at least one --object or --collection")
    return objects


def _json_default(value):
    if hasattr(value, "tolist"):
        return value.tolist()
    return str(value)


def main(argv):
    package = _package()
    try:
        arguments = parse_arguments(argv, package)
        settings = settings_from(arguments, package)
        objects = target_objects(arguments)
        if arguments.auto_segment:
            for obj in objects:
                package.auto_segmentation.auto_segment(obj, clusters=arguments.auto_segment)
            settings.update(segmentation_source='ATTRIBUTE', attribute_name=package.auto_segmentation.INITIAL_ATTRIBUTE)
        jobs = package.jobs.run_synchronously(bpy.context, objects, settings)
    except (ValueError, package.native.NativeModuleError) as error:
        print("segrefine: error: %s" % error, file=sys.stderr, flush=True)
        return 2
    for job in jobs:
        for warning in job.summary["warnings"]:
            print("segrefine: %s: %s" % (job.name, warning), file=sys.stderr, flush=True)
    if arguments.report:
        with open(arguments.report, "w") as stream:
            json.dump({job.name: dict(job.result.report, results=job.summary) for job in jobs}, stream, indent=2,
                      default=_json_default)
    if arguments.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(arguments.save))
    return 0


if __name__ == "__main__":
    try:
        code = main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
    except SystemExit as done:  # argparse: --help, or a bad argument
        code = done.code
    if code:
        sys.exit(code)
