#!/usr/bin/env python3
"""The ROS 2 package fleet_msgs from the fleet's IDL: one .msg file per struct, whose CDR is the
same as the IDL type's, so ROS 2 nodes read the fleet's topics under the ros2 profile set
(docs/ros2.md). Also, per struct, its full definition as rosbag2 and MCAP store it (the message
followed by each message it uses, after a line of 80 '='), for tools that record without ROS 2.

Mapping (the CDR does not change; only names that ROS 2 forbids do):
  double float64, float float32, boolean bool, octet byte, char char, short int16,
  unsigned short uint16, long int32, unsigned long uint32, long long int64,
  unsigned long long uint64, string string, string<N> string<=N;
  T x[N] -> T[N] x; sequence<T> -> T[]; sequence<T, N> -> T[<=N];
  an enum -> uint32 (its CDR), with its values as constants of each message that uses it;
  @key is dropped (ROS 2 messages have no key);
  a field name is lowercased (ROS 2 wants [a-z][a-z0-9_]*: p_W -> p_w); a name that is a keyword
  of the languages ROS 2 generates code for is renamed (RENAMES), any other one stops the run.

Usage: idl_to_msg.py --out DIR --version X.Y.Z IDL...  (writes DIR/fleet_msgs and DIR/schemas)
"""
import argparse
import os
import re
import sys

PACKAGE = "fleet_msgs"
PRIMITIVES = {
    "double": "float64", "float": "float32", "boolean": "bool", "octet": "byte", "char": "char",
    "short": "int16", "unsigned short": "uint16", "long": "int32", "unsigned long": "uint32",
    "long long": "int64", "unsigned long long": "uint64", "string": "string",
}
RENAMES = {"from": "from_id"}  # a Python keyword: rosidl cannot generate it
KEYWORDS = {"and", "as", "assert", "break", "class", "continue", "def", "del", "elif", "else", "except",
            "finally", "for", "global", "if", "import", "in", "is", "lambda", "not", "or", "pass", "raise",
            "return", "try", "while", "with", "yield", "int", "float", "bool", "char", "double", "long",
            "short", "new", "delete", "namespace", "operator", "private", "public", "template", "this",
            "throw", "typename", "union", "unsigned", "virtual", "void"}
SEPARATOR = "=" * 80


class IdlError(Exception):
    pass


def strip_comments(text):
    """The text without /* */ comments; // comments are kept (they document the fields)."""
    return re.sub(r"/\*.*?\*/", "", text, flags=re.S)


def parse(path, structs, enums, order):
    """Structs (name -> [(type, name, array, comment)]) and enums (name -> [values]) of one file."""
    text = strip_comments(open(path, encoding="utf-8").read())
    current, kind = None, None
    for number, raw in enumerate(text.splitlines(), 1):
        code, _, comment = raw.partition("//")
        code, comment = code.strip(), comment.strip()
        where = f"{path}:{number}"
        if not code or code.startswith("#"):
            continue
        if re.fullmatch(r"module\s+\w+\s*\{", code) or code in ("};", "}"):
            if code.startswith("}"):
                current, kind = None, None
            continue
        m = re.fullmatch(r"(struct|enum)\s+(\w+)\s*\{", code)
        if m:
            kind, current = m.group(1), m.group(2)
            if kind == "struct":
                structs[current] = []
                order.append((current, path))
            else:
                enums[current] = []
            continue
        if kind == "enum":
            for value in filter(None, (v.strip() for v in code.split(","))):
                if not re.fullmatch(r"[A-Z][A-Z0-9_]*", value):
                    raise IdlError(f"{where}: enum value {value!r} is not an UPPER_CASE name")
                enums[current].append(value)
            continue
        if kind == "struct":
            code = re.sub(r"@key\s+", "", code)
            m = re.fullmatch(r"(sequence<\s*[\w ]+?\s*(?:,\s*\d+\s*)?>|string<\s*\d+\s*>|[\w ]+?)\s+(\w+)"
                             r"\s*(?:\[\s*(\d+)\s*\])?\s*;", code)
            if not m:
                raise IdlError(f"{where}: cannot read the member {code!r}")
            structs[current].append((re.sub(r"\s+", " ", m.group(1)), m.group(2), m.group(3), comment))
            continue
        raise IdlError(f"{where}: unexpected {code!r}")


def ros_field_name(name, where):
    out = name.lower()
    out = RENAMES.get(out, out)
    if out in KEYWORDS:
        raise IdlError(f"{where}: the field name {name!r} is a keyword of a language ROS 2 generates code for; "
                       f"add a rename to RENAMES in {os.path.basename(__file__)}")
    if not re.fullmatch(r"[a-z][a-z0-9_]*", out) or "__" in out or out.endswith("_"):
        raise IdlError(f"{where}: the field name {name!r} cannot be a ROS 2 field name")
    return out


def ros_type(idl_type, structs, enums, where):
    """The .msg type of an IDL member type, and the struct and enum names it uses."""
    m = re.fullmatch(r"sequence<\s*([\w ]+?)\s*(?:,\s*(\d+)\s*)?>", idl_type)
    if m:
        element, uses = ros_type(m.group(1), structs, enums, where)
        return element + (f"[<={m.group(2)}]" if m.group(2) else "[]"), uses
    m = re.fullmatch(r"string<\s*(\d+)\s*>", idl_type)
    if m:
        return f"string<={m.group(1)}", set()
    if idl_type in PRIMITIVES:
        return PRIMITIVES[idl_type], set()
    if idl_type in enums:
        return "uint32", {idl_type}
    if idl_type in structs:
        return idl_type, {idl_type}
    raise IdlError(f"{where}: unknown type {idl_type!r}")


def message(name, source, structs, enums):
    """The .msg text of struct `name`, and the structs it uses directly."""
    lines = [f"# {PACKAGE}/{name}: generated from {os.path.basename(source)} by idl_to_msg.py; do not edit."]
    fields, used_structs, used_enums = [], [], []
    for idl_type, field, array, comment in structs[name]:
        where = f"{source}: {name}.{field}"
        msg_type, uses = ros_type(idl_type, structs, enums, where)
        if array:
            msg_type += f"[{array}]"
        for used in sorted(uses):
            target = used_enums if used in enums else used_structs
            if used not in target:
                target.append(used)
        fields.append(f"{msg_type} {ros_field_name(field, where)}" + (f"  # {comment}" if comment else ""))
    for enum in used_enums:
        lines.append(f"# {enum} (an IDL enum: its CDR is a uint32)")
        lines.extend(f"uint32 {value}={i}" for i, value in enumerate(enums[enum]))
    lines.extend(fields)
    return "\n".join(lines) + "\n", used_structs


def full_definition(name, texts, uses):
    """rosbag2's concatenated definition: the message, then every message it uses, once each."""
    seen, queue, parts = {name}, list(uses[name]), [texts[name]]
    while queue:
        dep = queue.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        parts.append(f"{SEPARATOR}\nMSG: {PACKAGE}/{dep}\n{texts[dep]}")
        queue.extend(uses[dep])
    return "\n".join(parts)


def package_files(names, version):
    package_xml = f"""<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- Generated by idl_to_msg.py from the fleet's IDL; do not edit. -->
<package format="3">
  <name>{PACKAGE}</name>
  <version>{version}</version>
  <description>The messages of the fleet flight stack, as its ros2 profile set publishes them (rt/fleet/...).</description>
  <maintainer email="maintainers@users.noreply.example">fleet maintainers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
"""
    msgs = "\n".join(f'  "msg/{n}.msg"' for n in names)
    cmake = f"""# Generated by idl_to_msg.py from the fleet's IDL; do not edit. Build in a colcon workspace.
cmake_minimum_required(VERSION 3.8)
project({PACKAGE})
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${{PROJECT_NAME}}
{msgs}
)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
"""
    return package_xml, cmake


def write_if_changed(path, text):
    if os.path.exists(path) and open(path, encoding="utf-8").read() == text:
        return
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--version", required=True)
    parser.add_argument("idl", nargs="+")
    args = parser.parse_args()
    structs, enums, order = {}, {}, []
    try:
        for path in args.idl:
            parse(path, structs, enums, order)
        texts, uses = {}, {}
        for name, source in order:
            texts[name], uses[name] = message(name, source, structs, enums)
    except (IdlError, OSError) as e:
        print(f"idl_to_msg: {e}", file=sys.stderr)
        return 1
    package = os.path.join(args.out, PACKAGE)
    os.makedirs(os.path.join(package, "msg"), exist_ok=True)
    os.makedirs(os.path.join(args.out, "schemas"), exist_ok=True)
    names = sorted(texts)
    for name in names:
        write_if_changed(os.path.join(package, "msg", f"{name}.msg"), texts[name])
        write_if_changed(os.path.join(args.out, "schemas", f"{name}.ros2msg"), full_definition(name, texts, uses))
    package_xml, cmake = package_files(names, args.version)
    write_if_changed(os.path.join(package, "package.xml"), package_xml)
    write_if_changed(os.path.join(package, "CMakeLists.txt"), cmake)
    return 0


if __name__ == "__main__":
    sys.exit(main())
