// The subset of dcmjs (1.1.0, which ships no declarations) the tests use to write DICOM fixtures.
declare module 'dcmjs' {
  const dcmjs: {
    data: {
      /** A naturalized dataset (keywords, `_meta`, `_vrMap`) written as a Part 10 file. */
      datasetToBuffer(dataset: Record<string, unknown>): Uint8Array;
    };
  };
  export default dcmjs;
}
