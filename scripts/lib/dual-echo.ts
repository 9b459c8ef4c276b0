/**
 * A dual-echo study made from the MR sample, for the import's choice of stack: another patient
 * ID, study and series (UIDs of the same length, so every element keeps its length), each file
 * twice in one series, echo 1 as it is and echo 2 with every value raised by 3000.
 */
export function dualEchoStudy(files: Buffer[]): Buffer[] {
  const edit = (file: Buffer, echo: 1 | 2) => {
    const text = file
      .toString('latin1')
      .replaceAll('123565', '654321')
      .replaceAll('0.0.0.0.2.8811.20010413115754.12432', '0.0.0.0.2.8811.20010413115754.99999')
      .replaceAll('0.0.0.0.3.8811.2.20010413115754.12432', '0.0.0.0.3.8811.2.20010413115754.99999')
      .replace(/(0\.0\.0\.0\.1\.8811\.2\.\d+\.20010413115754\.)12432/g, `$19999${echo}`);
    const bytes = Buffer.from(text, 'latin1');
    // EchoNumbers (0018,0086) IS, explicit VR little endian: its one digit.
    const echoAt = bytes.indexOf(Buffer.from([0x18, 0x00, 0x86, 0x00, 0x49, 0x53]));
    if (echoAt < 0) throw new Error('the MR sample has no EchoNumbers');
    bytes[echoAt + 8] = 0x30 + echo;
    if (echo === 2) {
      // PixelData (7FE0,0010) OW: its 16-bit values, as long as the element says (the file goes on after it).
      const pixels = bytes.indexOf(Buffer.from([0xe0, 0x7f, 0x10, 0x00, 0x4f, 0x57]));
      if (pixels < 0) throw new Error('the MR sample has no native PixelData');
      const start = pixels + 12;
      const end = start + bytes.readUInt32LE(pixels + 8);
      for (let i = start; i + 1 < end; i += 2) bytes.writeUInt16LE((bytes.readUInt16LE(i) + 3000) & 0xffff, i);
    }
    return bytes;
  };
  return files.flatMap((f) => [edit(f, 1), edit(f, 2)]);
}
