/** PLY scalar types, with the `int8…float64` aliases folded onto the classic names. */
export type PlyScalarType = 'char' | 'uchar' | 'short' | 'ushort' | 'int' | 'uint' | 'float' | 'double';

export type PlyFormat = 'binary_little_endian' | 'binary_big_endian' | 'ascii';

const TYPE_ALIASES: Readonly<Record<string, PlyScalarType>> = {
  char: 'char',
  int8: 'char',
  uchar: 'uchar',
  uint8: 'uchar',
  short: 'short',
  int16: 'short',
  ushort: 'ushort',
  uint16: 'ushort',
  int: 'int',
  int32: 'int',
  uint: 'uint',
  uint32: 'uint',
  float: 'float',
  float32: 'float',
  double: 'double',
  float64: 'double',
};

export const SCALAR_SIZE: Readonly<Record<PlyScalarType, number>> = {
  char: 1,
  uchar: 1,
  short: 2,
  ushort: 2,
  int: 4,
  uint: 4,
  float: 4,
  double: 8,
};

export function parseScalarType(name: string): PlyScalarType | undefined {
  return TYPE_ALIASES[name];
}

/** Reads one binary scalar as a JS number. */
export function readScalar(view: DataView, offset: number, type: PlyScalarType, littleEndian: boolean): number {
  switch (type) {
    case 'float':
      return view.getFloat32(offset, littleEndian);
    case 'double':
      return view.getFloat64(offset, littleEndian);
    case 'uchar':
      return view.getUint8(offset);
    case 'char':
      return view.getInt8(offset);
    case 'short':
      return view.getInt16(offset, littleEndian);
    case 'ushort':
      return view.getUint16(offset, littleEndian);
    case 'int':
      return view.getInt32(offset, littleEndian);
    case 'uint':
      return view.getUint32(offset, littleEndian);
  }
}
