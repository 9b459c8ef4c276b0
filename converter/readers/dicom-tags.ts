/**
 * The DICOM attributes the readers use, by their keyword (PS3.6), as dicom-parser names them
 * ('x' + group + element). One table, so code says which attribute it reads and messages can name it.
 */
export const TAG = {
  TransferSyntaxUID: 'x00020010',
  Modality: 'x00080060',
  SeriesDescription: 'x0008103e',
  SliceThickness: 'x00180050',
  SpacingBetweenSlices: 'x00180088',
  SeriesInstanceUID: 'x0020000e',
  ImagePositionPatient: 'x00200032',
  ImageOrientationPatient: 'x00200037',
  PlanePositionSequence: 'x00209113',
  PlaneOrientationSequence: 'x00209116',
  SamplesPerPixel: 'x00280002',
  PhotometricInterpretation: 'x00280004',
  NumberOfFrames: 'x00280008',
  Rows: 'x00280010',
  Columns: 'x00280011',
  PixelSpacing: 'x00280030',
  BitsAllocated: 'x00280100',
  BitsStored: 'x00280101',
  HighBit: 'x00280102',
  PixelRepresentation: 'x00280103',
  PixelPaddingValue: 'x00280120',
  PixelPaddingRangeLimit: 'x00280121',
  RescaleIntercept: 'x00281052',
  RescaleSlope: 'x00281053',
  LossyImageCompression: 'x00282110',
  PixelMeasuresSequence: 'x00289110',
  PixelValueTransformationSequence: 'x00289145',
  SharedFunctionalGroupsSequence: 'x52009229',
  PerFrameFunctionalGroupsSequence: 'x52009230',
  PixelData: 'x7fe00010',
} as const;

export type TagKeyword = keyof typeof TAG;

const KEYWORDS = new Map<string, TagKeyword>(Object.entries(TAG).map(([k, v]) => [v, k as TagKeyword]));

/** An attribute's keyword for a message (the tag itself when the table does not hold it). */
export function tagName(tag: string): string {
  return KEYWORDS.get(tag) ?? tag;
}
