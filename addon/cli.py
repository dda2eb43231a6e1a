# SPDX-License-Identifier: GPL-3.0-or-later
"""Background refinement from the command line:

    blender -b scene.blend --python <add-on dir>/cli.py -- --object NAME [--object NAME2] [--collection C]
        [--source FACE_MAPS|ATTRIBUTE|MATERIAL|FACE_SETS|SELECTION|VERTEX_GROUP|COLOUR_REGIONS] [--attribute A]
        [--vertex-group G] [--colour-source NONE|ATTRIBUTE|IMAGE] [--colour-attribute A] [--image NAME]
        [--criterion concavity|colour|constriction] [--scheme explicit|semi_implicit] [--band-rings N]
        [--reinit-interval N] [--max-steps N] [--gamma X] [--balloon X] [--keep-segments]
        [--auto-segment K] [--save OUT.blend] [--report OUT.json]

Writes the same outputs as the panel (see blender_io.py). Exit code 0 on success, 2 on bad input with a one-line
reason on stderr. The add-on does not need to be installed or enabled: this file imports its own package.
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


def parse_arguments(argv):
    parser = argparse.ArgumentParser(prog="blender -b FILE --python cli.py --", description=__doc__.split("\n")[0])
    parser.add_argument("--object", action="append", default=[], help="mesh object to refine (repeatable)")
    parser.add_argument("--collection", action="append", default=[], help="refine every mesh in this collection")
    parser.add_argument("--source", default="FACE_MAPS", help="segmentation source")
    parser.add_argument("--attribute", default="", help="face attribute (source ATTRIBUTE)")
    parser.add_argument("--vertex-group", default="", help="vertex group (source VERTEX_GROUP)")
    parser.add_argument("--colour-source", default="NONE", help="NONE, ATTRIBUTE or IMAGE")
    parser.add_argument("--colour-attribute", default="", help="colour attribute name")
    parser.add_argument("--image", default="", help="image datablock name (colour source IMAGE)")
    parser.add_argument("--criterion", help="concavity, colour or constriction (default: the core's)")
    parser.add_argument("--scheme", help="explicit or semi_implicit (default: the core's)")
    parser.add_argument("--band-rings", type=int)
    parser.add_argument("--reinit-interval", type=int)
    parser.add_argument("--max-steps", type=int)
    parser.add_argument("--gamma", type=float)
    parser.add_argument("--balloon", type=float)
    parser.add_argument("--keep-segments", action="store_true", default=None)
    parser.add_argument("--thickness", type=float, help="curve bevel as a fraction of the mean edge length")
    parser.add_argument("--auto-segment", type=int, metavar="K",
                        help="segment each object automatically into K parts first (source becomes that attribute)")
    parser.add_argument("--save", help="save the .blend here afterwards")
    parser.add_argument("--report", help="write the reports as JSON here")
    return parser.parse_args(argv)


def settings_from(arguments, properties):
    settings = properties.default_settings()
    settings.update(segmentation_source=arguments.source.upper(), attribute_name=arguments.attribute,
                    vertex_group=arguments.vertex_group, colour_source=arguments.colour_source.upper(),
                    colour_attribute=arguments.colour_attribute)
    for name in ("criterion", "scheme"):
        if getattr(arguments, name) is not None:
            settings[name] = getattr(arguments, name).upper().replace("-", "_")
    for name in ("band_rings", "reinit_interval", "max_steps", "gamma", "balloon", "keep_segments"):
        if getattr(arguments, name) is not None:
            settings[name] = getattr(arguments, name)
    if arguments.thickness is not None:
        settings["curve_thickness"] = arguments.thickness
    if arguments.image:
        settings["image"] = bpy.data.images.get(arguments.image)
        if settings["image"] is None:
            raise ValueError("no image named %r in this file" % arguments.image)
    return settings


def target_objects(arguments):
    objects = []
    for name in arguments.object:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise ValueError("no object named %r in this file" % name)
        objects.append(obj)
    for name in arguments.collection:
        collection = bpy.data.collections.get(name)
        if collection is None:
            raise ValueError("no collection named %r in this file" % name)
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
    operators, properties = package.operators, package.properties
    arguments = parse_arguments(argv)
    try:
        settings = settings_from(arguments, properties)
        objects = target_objects(arguments)
        if arguments.auto_segment:
            for obj in objects:
                operators.auto_segment(obj, clusters=arguments.auto_segment)
            settings.update(segmentation_source='ATTRIBUTE', attribute_name=operators.INITIAL_ATTRIBUTE)
        jobs = operators.run_synchronously(bpy.context, objects, settings)
    except (ValueError, package.native.NativeModuleError) as error:
        print("segrefine: error: %s" % error, file=sys.stderr, flush=True)
        return 2
    if arguments.report:
        with open(arguments.report, "w") as stream:
            json.dump({job.name: job.result.report for job in jobs}, stream, indent=2, default=_json_default)
    if arguments.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(arguments.save))
    return 0


if __name__ == "__main__":
    code = main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
    if code:
        sys.exit(code)
