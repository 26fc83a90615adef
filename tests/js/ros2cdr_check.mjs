// The dashboard's decoder (host/live/www/ros2cdr.mjs) on what a live run does not send: schemas
// with constants (a string one holding '#'), default values, comments, bounded strings and
// sequences, fixed arrays of messages, every primitive, types named without their package, and
// an empty message. Random messages of each are written by the reference writer we did not
// write (@foxglove/rosmsg2-serialization's MessageWriter) and read by its MessageReader and by
// ours; they must agree, and cut-short messages must be refused with a DecodeError.
// Prints what failed and exits 1 if anything did.
// usage: node ros2cdr_check.mjs
import { parse } from "@foxglove/rosmsg";
import { MessageReader, MessageWriter } from "@foxglove/rosmsg2-serialization";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const { makeDecoder, DecodeError, SchemaError } = await import(
  pathToFileURL(path.join(here, "../../host/live/www/ros2cdr.mjs")).href
);

const SEP = "=".repeat(80);
const SCHEMAS = {
  "test_msgs/msg/Everything": [
    "# a comment line, then every primitive",
    "bool b",
    "byte by",
    "char ch",
    "int8 i8",
    "uint8 u8",
    "int16 i16   # a trailing comment",
    "uint16 u16",
    "int32 i32",
    "uint32 u32",
    "int64 i64",
    "uint64 u64",
    "float32 f32",
    "float64 f64",
    "string s",
    "string<=8 bounded",
    "int32 LIMIT=7",
    'string GREETING="hello # not a comment"',
    "uint8 with_default 3",
    "float64[] doubles",
    "float64[3] fixed_doubles",
    "int16[<=4] bounded_shorts",
    "bool[] flags",
    "string[] names",
    "int64[] longs",
    "uint8[] bytes",
    "float32[2] pair",
    "Inner[2] two_inner",
    "test_msgs/Inner[] inners",
    "test_msgs/Empty nothing",
    "uint8 last",
    SEP,
    "MSG: test_msgs/Inner",
    "uint8 tag",
    "float64 value",
    "string label",
    "int32[] counts",
    SEP,
    "MSG: test_msgs/Empty",
    "",
  ].join("\n"),
  // Alignment after odd sizes: a byte, then an 8-byte value, sequences of each.
  "test_msgs/msg/Odd": ["uint8 a", "float64 b", "uint8[] c", "float64[] d", "int8 e", "uint64[] f"].join("\n"),
};

let seed = 12345;
const random = () => {
  seed = (seed * 1103515245 + 12345) % 2147483648;
  return seed / 2147483648;
};
const int = (lo, hi) => lo + Math.floor(random() * (hi - lo + 1));
const text = (n) => Array.from({ length: n }, () => "abcxyz #é"[int(0, 8)]).join("");

// A random value of a parsed field type (the reference parser's definitions).
function value(defs, f) {
  const one = () => {
    switch (f.type) {
      case "bool": return random() < 0.5;
      case "int8": return int(-128, 127);
      case "uint8": case "byte": case "char": return int(0, 255);
      case "int16": return int(-32768, 32767);
      case "uint16": return int(0, 65535);
      case "int32": return int(-2147483648, 2147483647);
      case "uint32": return int(0, 4294967295);
      case "int64": return BigInt(int(-1e9, 1e9)) * 1000003n;
      case "uint64": return BigInt(int(0, 1e9)) * 1000003n;
      case "float32": return Math.fround((random() - 0.5) * 1e4);
      case "float64": return random() < 0.1 ? NaN : (random() - 0.5) * 1e9;
      case "string": return text(int(0, f.upperBound ?? 12));
      default: return message(defs, f.type);
    }
  };
  if (!f.isArray) return one();
  const n = f.arrayLength ?? int(0, f.arrayUpperBound ?? 6);
  return Array.from({ length: n }, one);
}

function message(defs, name) {
  const d = defs.find((x) => x.name === name);
  const m = {};
  for (const f of d.definitions) if (!f.isConstant) m[f.name] = value(defs, f);
  return m;
}

const same = (x, y) => x === y || (Number.isNaN(x) && Number.isNaN(y));
function difference(a, b) {
  if (ArrayBuffer.isView(a) || ArrayBuffer.isView(b)) {
    if (!ArrayBuffer.isView(a) || !ArrayBuffer.isView(b) || a.constructor !== b.constructor)
      return `: ${a?.constructor?.name} vs ${b?.constructor?.name}`;
    if (a.length !== b.length) return `: length ${a.length} vs ${b.length}`;
    for (let i = 0; i < a.length; ++i) if (!same(a[i], b[i])) return `[${i}]: ${a[i]} vs ${b[i]}`;
    return null;
  }
  if (typeof a !== typeof b) return `: ${typeof a} vs ${typeof b}`;
  if (typeof a === "number") return same(a, b) ? null : `: ${a} vs ${b}`;
  if (a === null || typeof a !== "object") return a === b ? null : `: ${a} vs ${b}`;
  if (Array.isArray(a)) {
    if (!Array.isArray(b) || a.length !== b.length) return ": arrays differ in length";
    for (let i = 0; i < a.length; ++i) {
      const d = difference(a[i], b[i]);
      if (d) return `[${i}]${d}`;
    }
    return null;
  }
  const ka = Object.keys(a).sort().join();
  const kb = Object.keys(b).sort().join();
  if (ka !== kb) return `: fields ${ka} vs ${kb}`;
  for (const k of Object.keys(a)) {
    const d = difference(a[k], b[k]);
    if (d) return `.${k}${d}`;
  }
  return null;
}

const failures = [];
let compared = 0;
for (const [name, schema] of Object.entries(SCHEMAS)) {
  const defs = parse(schema, { ros2: true });
  const writer = new MessageWriter(defs);
  const reader = new MessageReader(defs);
  const ours = makeDecoder(name, schema);
  for (let k = 0; k < 300; ++k) {
    const m = message(defs, defs[0].name);
    const bytes = writer.writeMessage(m);
    const d = difference(reader.readMessage(bytes), ours(bytes));
    if (d) {
      failures.push(`${name} #${k}${d}`);
      break;
    }
    compared += 1;
    for (let cut = 4; cut < bytes.byteLength - 3; cut += Math.max(1, Math.floor(bytes.byteLength / 40))) {
      try {
        ours(bytes.subarray(0, cut));
        failures.push(`${name} #${k}: ${cut} of ${bytes.byteLength} bytes decoded`);
        break;
      } catch (e) {
        if (!(e instanceof DecodeError)) {
          failures.push(`${name} #${k}: ${cut} of ${bytes.byteLength} bytes: ${e.constructor.name}`);
          break;
        }
      }
    }
  }
}
// Bad schemas and bytes are refused with the module's own errors.
for (const [schema, why] of [
  ["int32 a\nNoSuch b\n", "an undefined type"],
  ["int32 a\n" + SEP + "\nnot MSG\n", "a section without MSG:"],
  ["int32 [] a\n", "a malformed line"],
  ["wstring w\n", "wstring"],
]) {
  try {
    makeDecoder("test_msgs/msg/Bad", schema);
    failures.push(`schema with ${why} accepted`);
  } catch (e) {
    if (!(e instanceof SchemaError)) failures.push(`schema with ${why}: ${e.constructor.name}`);
  }
}
const decoder = makeDecoder("test_msgs/msg/Odd", SCHEMAS["test_msgs/msg/Odd"]);
for (const [bytes, why] of [
  [new Uint8Array([0, 1]), "no header"],
  [new Uint8Array([0, 3, 0, 0, 1, 2, 3, 4]), "a parameter-list representation"],
  [new Uint8Array([0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 255, 255, 255, 255]), "a huge count"],
]) {
  try {
    decoder(bytes);
    failures.push(`bytes with ${why} decoded`);
  } catch (e) {
    if (!(e instanceof DecodeError)) failures.push(`bytes with ${why}: ${e.constructor.name}`);
  }
}
console.log(`${compared} messages compared; ${failures.length} failures`);
for (const f of failures) console.log(`FAIL ${f}`);
process.exit(failures.length === 0 && compared === 600 ? 0 : 1);
