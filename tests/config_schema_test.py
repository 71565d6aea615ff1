#!/usr/bin/env python3
"""Holds the JSON Schemas in config/schema/ and microsim's C++ readers to each other.

Usage: config_schema_test.py MICROSIM_BINARY CONFIG_DIR

1. Every shipped config names its schema in "$schema", validates against it, and
   `microsim check` reads it.
2. For each schema, a file with every optional key (values from the schema's
   "examples") validates and `microsim check` accepts it.
3. In that file, an unknown key added to any object is refused by both, and the C++
   error names the key's path and lists exactly the keys the schema allows there.
4. Removing any required key is refused by both.

Uses Debian's python3-jsonschema. Prints one line per check and "N passed, N failed".
"""
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile

import jsonschema

MICROSIM, CONFIG = sys.argv[1], sys.argv[2]
SCHEMA_DIR = os.path.join(CONFIG, "schema")
# kind -> the folder of config/ its files live in (relative paths in a file resolve
# against its own folder, so generated files go where shipped ones are)
KINDS = {"scenario": "scenarios", "tf": "tf", "tissues": ".", "instruments": ".", "probe": "probe", "device-hid": "devices",
         "device-usb": "devices", "raw-sidecar": ".", "bench-script": "bench"}

passed, failed = 0, 0


def report(ok, what):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
    print(("ok    " if ok else "FAIL  ") + what, flush=True)


def load_schema(kind):
    with open(os.path.join(SCHEMA_DIR, kind + ".schema.json")) as f:
        return json.load(f)


def resolve(node, root):
    """The node with its $ref followed (siblings of $ref win, as in 2020-12's allOf)."""
    while "$ref" in node:
        target = root
        for part in node["$ref"].lstrip("#/").split("/"):
            target = target[part]
        merged = dict(target)
        for k, v in node.items():
            if k == "$ref":
                continue
            if k == "properties" and "properties" in merged:
                merged["properties"] = {**merged["properties"], **v}
            else:
                merged[k] = v
        node = merged
    return node


def generate(node, root, path, objects):
    """A value for `node` with every optional key; records (path, schema) of each object."""
    node = resolve(node, root)
    if "properties" in node or "patternProperties" in node:
        out = {}
        # Keys that exclude one another ("offset" or "name") name the ones to leave out.
        skip = set(node.get("x-microsim-generate-without", []))
        for key, sub in node.get("properties", {}).items():
            if key not in skip:
                out[key] = generate(sub, root, path + [key], objects)
        for _pattern, sub in node.get("patternProperties", {}).items():
            key = node["propertyNames"]["examples"][0]
            out[key] = generate(sub, root, path + [key], objects)
        objects.append((path, node))
        return out
    if "examples" in node:
        return copy.deepcopy(node["examples"][0])
    if "const" in node:
        return node["const"]
    if "enum" in node:
        return node["enum"][0]
    if node.get("type") == "array" and "items" in node:
        return [generate(node["items"], root, path + [0], objects)]
    raise SystemExit("schema node at %s has no example: %s" % (path, node))


def path_text(path):
    out = ""
    for p in path:
        out += "[%d]" % p if isinstance(p, int) else ("." if out else "") + p
    return out


def get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def valid(schema, doc):
    return jsonschema.Draft202012Validator(schema).is_valid(doc)


def check(path, kind=None):
    cmd = [MICROSIM, "check", path] + (["--kind", kind] if kind else [])
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout + r.stderr


def main():
    for name in sorted(os.listdir(SCHEMA_DIR)):
        with open(os.path.join(SCHEMA_DIR, name)) as f:
            jsonschema.Draft202012Validator.check_schema(json.load(f))
        report(True, "schema is valid: " + name)

    # 1. shipped configs
    shipped = []
    for folder in ("scenarios", "tf", "probe", "devices", "bench", "."):
        d = os.path.join(CONFIG, folder)
        shipped += [os.path.join(d, n) for n in sorted(os.listdir(d)) if n.endswith(".json")]
    for path in shipped:
        with open(path) as f:
            doc = json.load(f)
        ref = doc.get("$schema", "")
        kind = os.path.basename(ref).replace(".schema.json", "")
        if kind not in KINDS:
            report(False, "%s: \"$schema\" names no microsim schema (%r)" % (path, ref))
            continue
        target = os.path.normpath(os.path.join(os.path.dirname(path), ref))
        report(os.path.samefile(target, os.path.join(SCHEMA_DIR, kind + ".schema.json")),
               "%s: \"$schema\" resolves to config/schema/%s.schema.json" % (path, kind))
        errors = [e.message for e in jsonschema.Draft202012Validator(load_schema(kind)).iter_errors(doc)]
        report(not errors, "%s validates against its schema %s" % (path, errors[:1]))
        rc, out = check(path)
        report(rc == 0, "%s: microsim check exit %d %s" % (path, rc, out.strip()[:300]))

    tmp = tempfile.mkdtemp(prefix="microsim-schema-")
    try:
        for folder in ("tf", "probe", "devices", "bench", "schema"):
            shutil.copytree(os.path.join(CONFIG, folder), os.path.join(tmp, folder))
        os.makedirs(os.path.join(tmp, "scenarios"))
        shutil.copy(os.path.join(CONFIG, "tissues.json"), tmp)
        shutil.copy(os.path.join(CONFIG, "instruments.json"), tmp)
        # The scenario's example label and mask files, beside it: a scenario naming a
        # file that is not there is refused (check reads their names, not their voxels).
        for name in ("labels.nii.gz", "brain_mask.nii.gz"):
            open(os.path.join(tmp, "scenarios", name), "wb").close()
        for kind, folder in KINDS.items():
            schema = load_schema(kind)
            objects = []
            full = generate(schema, schema, [], objects)
            target = os.path.join(tmp, folder, "generated-" + kind + ".json")

            def write(doc):
                with open(target, "w") as f:
                    json.dump(doc, f, indent=1)

            # 2. every optional key
            write(full)
            report(valid(schema, full), "%s: the file with every key validates" % kind)
            rc, out = check(target, kind)
            report(rc == 0, "%s: microsim check accepts the file with every key (exit %d) %s" % (kind, rc, out.strip()[:300]))

            # 3. an unknown key in each object
            for path, node in objects:
                doc = copy.deepcopy(full)
                obj = get(doc, path)
                obj["zz_unknown"] = 1
                write(doc)
                where = path_text(path + ["zz_unknown"])
                report(not valid(schema, doc), "%s: schema refuses '%s'" % (kind, where))
                rc, out = check(target, kind)
                report(rc == 2 and ("field '%s'" % where) in out, "%s: microsim refuses '%s' (exit %d) %s" % (
                    kind, where, rc, out.strip()[:300]))
                if "patternProperties" not in node:
                    allowed = set(node.get("properties", {})) - ({"$schema"} if not path else set())
                    listed = out.split("(known keys: ")[1].rstrip(")\n").split(", ") if "(known keys: " in out else []
                    report(set(listed) == allowed, "%s: at '%s' microsim knows the schema's keys (C++ %s, schema %s)" % (
                        kind, path_text(path) or "top level", sorted(listed), sorted(allowed)))

            # 4. each required key removed
            for path, node in objects:
                for key in node.get("required", []):
                    doc = copy.deepcopy(full)
                    del get(doc, path)[key]
                    write(doc)
                    where = path_text(path + [key])
                    rc, out = check(target, kind)
                    report(not valid(schema, doc) and rc == 2,
                           "%s: both refuse a missing '%s' (exit %d) %s" % (kind, where, rc, out.strip()[:200]))
            os.remove(target)
    finally:
        shutil.rmtree(tmp)

    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed or not passed else 0


if __name__ == "__main__":
    sys.exit(main())
