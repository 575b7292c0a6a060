#!/usr/bin/env python3
"""firefleet's IDL types as ROS 2 interfaces: idl/*.idl -> firefleet_msgs/msg/*.msg.

Reads the plain OMG IDL 4 subset that idl/ uses (modules, integer constants, structs whose
fields are primitives, bounded or unbounded strings and sequences, and other structs of the same
files; @key annotations) and writes, for every struct, the ROS 2 .msg file with the same fields
in the same order. Both describe the same CDR bytes: ROS 2's rosidl maps .msg types to exactly
these IDL types (uint32 = unsigned long, int64 = long long, T[<=N] = sequence<T, N>, ...).
Optionally writes a C++ source with every type's MCAP schema (schema encoding "ros2msg": the
type's .msg text, then each type it nests after a line of 80 '=' and "MSG: pkg/Type"), and the
types under the DDS names ROS 2's middleware gives them (module firefleet_msgs::msg::dds_,
struct WorldTick_; constants as literals, @key kept) as one IDL file plus a C table of the
descriptors that Cyclone DDS's idlc makes of it (tests/ros2: another vendor's reader).
Anything outside that subset is an error naming the file and line.

Usage: idl_to_ros2msg.py --msg-dir DIR [--cc FILE] [--dds-idl FILE --dds-table FILE] IDL...
"""
import argparse
import os
import re
import sys

PACKAGE = "firefleet_msgs"

PRIMITIVES = {
    "boolean": "bool",
    "octet": "uint8",
    "char": "char",
    "short": "int16",
    "unsigned short": "uint16",
    "long": "int32",
    "unsigned long": "uint32",
    "long long": "int64",
    "unsigned long long": "uint64",
    "float": "float32",
    "double": "float64",
    "string": "string",
}


class IdlError(Exception):
    pass


def parse(path, constants, structs):
    """Adds the constants and structs of one IDL file (in order) to the two dicts."""
    modules = []
    current = None  # (name, fields) of the struct being read
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for number, raw in enumerate(lines, 1):
        where = f"{os.path.basename(path)}:{number}"
        code, _, comment = raw.partition("//")
        code = code.strip()
        comment = comment.strip()
        if not code:
            continue
        m = re.fullmatch(r"module (\w+) \{", code)
        if m:
            modules.append(m.group(1))
            continue
        if code == "};" and current is None:
            if not modules:
                raise IdlError(f"{where}: '}};' outside any module")
            modules.pop()
            continue
        m = re.fullmatch(r"const [\w ]+ (\w+) = (\d+);", code)
        if m and current is None:
            constants[m.group(1)] = int(m.group(2))
            continue
        m = re.fullmatch(r"struct (\w+) \{", code)
        if m and current is None:
            current = ("::".join(modules + [m.group(1)]), [])
            continue
        if code == "};" and current is not None:
            structs[current[0]] = current[1]
            current = None
            continue
        m = re.fullmatch(r"(@key )?(.+?) (\w+);", code)
        if m and current is not None:
            current[1].append((m.group(3), ros2_type(m.group(2), constants, structs, where),
                               m.group(1) is not None, comment, m.group(2)))
            continue
        raise IdlError(f"{where}: not in the IDL subset this generator reads: {code}")
    if current is not None or modules:
        raise IdlError(f"{os.path.basename(path)}: unterminated struct or module")


def bound(text, constants, where):
    text = text.strip()
    if text.isdigit():
        return int(text)
    if text in constants:
        return constants[text]
    raise IdlError(f"{where}: unknown bound {text}")


def ros2_type(idl, constants, structs, where):
    """The .msg type of an IDL type, as (element type, array suffix, nested struct or None)."""
    idl = idl.strip()
    m = re.fullmatch(r"sequence<(.+?)(?:, *(\w+))?>", idl)
    if m:
        element, _, nested = ros2_type(m.group(1), constants, structs, where)
        suffix = f"[<={bound(m.group(2), constants, where)}]" if m.group(2) else "[]"
        return element, suffix, nested
    m = re.fullmatch(r"string<(\w+)>", idl)
    if m:
        return f"string<={bound(m.group(1), constants, where)}", "", None
    if idl in PRIMITIVES:
        return PRIMITIVES[idl], "", None
    for name in structs:
        if name.split("::")[-1] == idl:
            return idl, "", name
    raise IdlError(f"{where}: unknown type {idl}")


def msg_text(name, fields):
    out = [f"# {name}, generated from idl/ by ros2/idl_to_ros2msg.py: edit the IDL, not this file."]
    for field, (element, suffix, _), key, comment, _idl in fields:
        notes = (["@key"] if key else []) + ([comment] if comment else [])
        line = f"{element}{suffix} {field}"
        out.append(line + (f"  # {'; '.join(notes)}" if notes else ""))
    return "\n".join(out) + "\n"


def schema_text(name, structs):
    """The MCAP ros2msg schema: the type's .msg text, then every nested type once."""
    parts = [msg_text(name, structs[name])]
    seen = {name}
    todo = [f[1][2] for f in structs[name] if f[1][2]]
    while todo:
        dep = todo.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        parts.append("=" * 80 + f"\nMSG: {PACKAGE}/{dep.split('::')[-1]}\n" + msg_text(dep, structs[dep]))
        todo += [f[1][2] for f in structs[dep] if f[1][2]]
    return "".join(parts)


def dds_idl(structs, constants):
    """Every struct under ROS 2's DDS names, in one IDL file (nested types first, as written)."""
    short = {name.split("::")[-1] for name in structs}
    out = ["// Generated from idl/*.idl by ros2/idl_to_ros2msg.py: firefleet's types under the DDS",
           "// names of ROS 2's middleware (firefleet_msgs::msg::dds_::WorldTick_).",
           "module firefleet_msgs {", "module msg {", "module dds_ {", ""]
    for name, fields in structs.items():
        out.append(f"struct {name.split('::')[-1]}_ {{")
        for field, _ros2, key, _comment, idl in fields:
            idl = re.sub(r"\b\w+\b", lambda m: str(constants[m.group(0)]) if m.group(0) in constants
                         else m.group(0) + "_" if m.group(0) in short else m.group(0), idl)
            out.append(f"  {'@key ' if key else ''}{idl} {field};")
        out.append("};")
        out.append("")
    out += ["};", "};", "};", ""]
    return "\n".join(out)


def dds_table(structs, header):
    rows = "".join(f'    {{"{n.split("::")[-1]}", &firefleet_msgs_msg_dds__{n.split("::")[-1]}__desc}},\n'
                   for n in structs)
    return ("// Generated by ros2/idl_to_ros2msg.py: every type's Cyclone DDS descriptor by its name.\n"
            f'#include "{header}"\n#include "ros2_types.h"\n\n'
            "const struct Ros2Type kRos2Types[] = {\n" + rows + "    {0, 0}};\n")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--msg-dir", required=True)
    p.add_argument("--cc")
    p.add_argument("--dds-idl")
    p.add_argument("--dds-table")
    p.add_argument("idl", nargs="+")
    a = p.parse_args()
    constants, structs = {}, {}
    try:
        for path in a.idl:
            parse(path, constants, structs)
    except (IdlError, OSError) as e:
        sys.exit(f"idl_to_ros2msg: {e}")
    os.makedirs(a.msg_dir, exist_ok=True)
    for name, fields in structs.items():
        with open(os.path.join(a.msg_dir, name.split("::")[-1] + ".msg"), "w", encoding="utf-8") as f:
            f.write(msg_text(name, fields))
    if a.cc:
        rows = []
        for name in structs:
            short = name.split("::")[-1]
            rows.append(f'      {{"{name}", "{PACKAGE}/msg/{short}", R"ros2msg({schema_text(name, structs)})ros2msg"}},\n')
        with open(a.cc, "w", encoding="utf-8") as f:
            f.write("// Generated from idl/*.idl by ros2/idl_to_ros2msg.py: every type's MCAP ros2msg schema.\n"
                    '#include "tools/viz/dds/ros2msg_texts.h"\n\nnamespace firefleet::viz {\n\n'
                    "const std::vector<Ros2Msg>& Ros2Msgs() {\n  static const std::vector<Ros2Msg> kMsgs = {\n"
                    + "".join(rows) + "  };\n  return kMsgs;\n}\n\n}  // namespace firefleet::viz\n")


    if a.dds_idl:
        with open(a.dds_idl, "w", encoding="utf-8") as f:
            f.write(dds_idl(structs, constants))
    if a.dds_table:
        header = os.path.splitext(os.path.basename(a.dds_idl))[0] + ".h"
        with open(a.dds_table, "w", encoding="utf-8") as f:
            f.write(dds_table(structs, header))


if __name__ == "__main__":
    main()
