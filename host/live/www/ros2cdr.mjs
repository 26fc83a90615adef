// ROS 2 messages from the bytes a Foxglove WebSocket server sends (message encoding "cdr") and
// the schema it advertised (schema encoding "ros2msg"), with nothing but this file: the
// dashboard's page imports it, and so does a node test that checks it against
// @foxglove/rosmsg2-serialization (tests/js/dashboard_cdr_check.mjs).
//
//   const decode = makeDecoder("sensor_msgs/msg/Image", schemaText);
//   const image = decode(bytes);   // {header: {...}, height, width, encoding, ..., data: Uint8Array}
//
// The schema text is the type's own definition, then each type it uses after a line of '=' and
// "MSG: pkg/Type". Field types: the primitives, strings (bounded or not), other message types
// (pkg/Type, or Type of the same package), fixed arrays T[N], sequences T[] and T[<=N]. Constants
// (TYPE NAME=value) and default values are read and left out of the message.
//
// The bytes: a 4-byte encapsulation header (CDR little- or big-endian, XCDR1), then the fields in
// order, each primitive aligned to its size (8 at most) counted from after the header; a string
// is a uint32 length with its NUL, then the bytes; a sequence a uint32 count, then the elements.
// Numeric arrays come out as typed arrays (a view of the bytes where aligned: an image's pixels
// are not copied), 64-bit integers as BigInt, as the reference decoder gives them.

const PRIMITIVES = {
  bool: { size: 1 },
  byte: { size: 1, array: Uint8Array },
  char: { size: 1, array: Uint8Array },
  int8: { size: 1, array: Int8Array },
  uint8: { size: 1, array: Uint8Array },
  int16: { size: 2, array: Int16Array },
  uint16: { size: 2, array: Uint16Array },
  int32: { size: 4, array: Int32Array },
  uint32: { size: 4, array: Uint32Array },
  int64: { size: 8, array: BigInt64Array },
  uint64: { size: 8, array: BigUint64Array },
  float32: { size: 4, array: Float32Array },
  float64: { size: 8, array: Float64Array },
  string: { size: 0 },
};

export class SchemaError extends Error {}
export class DecodeError extends Error {}

// "geometry_msgs/msg/Pose" → "geometry_msgs/Pose".
export function shortTypeName(name) {
  return name.replace("/msg/", "/");
}

// One field or constant line: {type, name, isArray, arrayLength (fixed arrays), isConstant,
// value (constants)}; null for a blank or comment line.
function parseLine(line, ownPackage) {
  // A string constant may hold '#': the value runs to the end of the line.
  const constant = /^\s*([A-Za-z0-9_/]+(?:<=\d+)?)\s+([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$/.exec(line);
  if (constant) {
    const type = constant[1].replace(/<=\d+$/, "");
    let value = constant[3];
    if (type !== "string") value = value.replace(/#.*$/, "").trim();
    return { type, name: constant[2], isConstant: true, value };
  }
  const text = line.replace(/#.*$/, "").trim();
  if (text === "") return null;
  const m = /^([A-Za-z0-9_/]+)(<=\d+)?(\[(<=)?(\d*)\])?\s+([A-Za-z][A-Za-z0-9_]*)(\s+.*)?$/.exec(text);
  if (!m) throw new SchemaError(`cannot read the schema line '${line.trim()}'`);
  let type = m[1];
  if (!(type in PRIMITIVES) && type !== "wstring") {
    if (type === "Header") type = "std_msgs/Header";
    else if (!type.includes("/")) type = `${ownPackage}/${type}`;
    else type = shortTypeName(type);
  }
  const field = { type, name: m[6], isConstant: false, isArray: Boolean(m[3]) };
  if (field.isArray && !m[4] && m[5] !== "") field.arrayLength = Number(m[5]);
  return field;
}

// The types of a ros2msg schema text: Map "pkg/Type" → [fields], and the name of the main one.
export function parseSchema(schemaName, text) {
  const main = shortTypeName(schemaName);
  const types = new Map();
  let current = main;
  let fields = [];
  const finish = () => {
    if (!types.has(current)) types.set(current, fields);
  };
  for (const raw of text.split(/\r?\n/)) {
    if (/^={3,}\s*$/.test(raw)) {
      finish();
      current = null;
      fields = [];
      continue;
    }
    if (current === null) {
      const m = /^\s*MSG:\s*(\S+)/.exec(raw);
      if (m) {
        current = shortTypeName(m[1]);
        continue;
      }
      if (raw.trim() === "") continue;
      throw new SchemaError(`expected 'MSG: pkg/Type' after a line of '=', found '${raw.trim()}'`);
    }
    const field = parseLine(raw, current.split("/")[0]);
    if (field && !field.isConstant) fields.push(field);
  }
  if (current !== null) finish();
  // Every type used is defined.
  for (const [name, list] of types) {
    for (const f of list) {
      if (f.type === "wstring") throw new SchemaError(`${name}.${f.name}: wstring is not supported`);
      if (!(f.type in PRIMITIVES) && !types.has(f.type))
        throw new SchemaError(`${name}.${f.name}: no definition of ${f.type} in the schema`);
    }
  }
  return { main, types };
}

class Reader {
  constructor(bytes) {
    if (!(bytes instanceof Uint8Array)) throw new DecodeError("the message is not a Uint8Array");
    if (bytes.byteLength < 4) throw new DecodeError(`a message of ${bytes.byteLength} bytes has no CDR header`);
    const kind = (bytes[0] << 8) | bytes[1];
    // 0x0000 CDR_BE, 0x0001 CDR_LE (XCDR1, what ROS 2 writes); the others are not plain CDR.
    if (kind !== 0 && kind !== 1)
      throw new DecodeError(`CDR representation 0x${kind.toString(16).padStart(4, "0")} is not supported (plain CDR only)`);
    this.little = kind === 1;
    this.bytes = bytes;
    this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    this.origin = 4; // alignment counts from after the header
    this.offset = 4;
    this.textDecoder = new TextDecoder("utf-8");
  }
  need(n) {
    if (this.offset + n > this.bytes.byteLength)
      throw new DecodeError(`the message ends at byte ${this.bytes.byteLength}: ${n} more needed at ${this.offset}`);
  }
  align(n) {
    const rem = (this.offset - this.origin) % n;
    if (rem !== 0) this.offset += n - rem;
  }
  primitive(type) {
    if (type === "string") return this.string();
    const size = PRIMITIVES[type].size;
    this.align(size);
    this.need(size);
    const v = this.view;
    const at = this.offset;
    this.offset += size;
    const le = this.little;
    switch (type) {
      case "bool": return v.getUint8(at) !== 0;
      case "byte": case "char": case "uint8": return v.getUint8(at);
      case "int8": return v.getInt8(at);
      case "int16": return v.getInt16(at, le);
      case "uint16": return v.getUint16(at, le);
      case "int32": return v.getInt32(at, le);
      case "uint32": return v.getUint32(at, le);
      case "int64": return v.getBigInt64(at, le);
      case "uint64": return v.getBigUint64(at, le);
      case "float32": return v.getFloat32(at, le);
      case "float64": return v.getFloat64(at, le);
      default: throw new DecodeError(`unknown primitive ${type}`);
    }
  }
  uint32() {
    return this.primitive("uint32");
  }
  string() {
    const length = this.uint32(); // with its NUL
    if (length === 0) return "";
    this.need(length);
    const end = this.bytes[this.offset + length - 1] === 0 ? length - 1 : length;
    const s = this.textDecoder.decode(this.bytes.subarray(this.offset, this.offset + end));
    this.offset += length;
    return s;
  }
  // n numbers of a primitive type as its typed array: a view where aligned, else a copy.
  numericArray(type, n) {
    const { size, array: Typed } = PRIMITIVES[type];
    if (n > 0) this.align(size);
    this.need(n * size);
    const start = this.bytes.byteOffset + this.offset;
    let out;
    // A view only where the bytes are in this machine's order (little-endian, as every browser's).
    if (start % size === 0 && (size === 1 || this.little)) {
      out = new Typed(this.bytes.buffer, start, n);
      this.offset += n * size;
    } else {
      out = new Typed(n);
      for (let i = 0; i < n; ++i) out[i] = this.primitive(type);
    }
    return out;
  }
}

// A function bytes → message for the schema's main type. SchemaError if the schema cannot be
// read; the function throws DecodeError for bytes that are not a message of it.
export function makeDecoder(schemaName, schemaText) {
  const { main, types } = parseSchema(schemaName, schemaText);
  if (!types.has(main)) throw new SchemaError(`the schema has no definition of ${main}`);

  const readComplex = (r, typeName) => {
    const fields = types.get(typeName);
    const out = {};
    // ROS 2 gives a message with no fields one uint8 member.
    if (fields.length === 0) {
      r.primitive("uint8");
      return out;
    }
    for (const f of fields) out[f.name] = readField(r, f);
    return out;
  };
  const readOne = (r, type) => (type in PRIMITIVES ? r.primitive(type) : readComplex(r, type));
  const readField = (r, f) => {
    if (!f.isArray) return readOne(r, f.type);
    const n = f.arrayLength !== undefined ? f.arrayLength : r.uint32();
    // Every element takes a byte at least: a count no message could hold is garbage, not a
    // reason to allocate.
    if (n > r.bytes.byteLength - r.offset)
      throw new DecodeError(`${f.name}: ${n} elements cannot fit in the ${r.bytes.byteLength - r.offset} bytes left`);
    if (f.type in PRIMITIVES && PRIMITIVES[f.type].array) return r.numericArray(f.type, n);
    const list = new Array(n);
    for (let i = 0; i < n; ++i) list[i] = readOne(r, f.type);
    return list;
  };
  return (bytes) => {
    const r = new Reader(bytes);
    try {
      return readComplex(r, main);
    } catch (e) {
      throw new DecodeError(`${main}: ${e.message}`);
    }
  };
}
