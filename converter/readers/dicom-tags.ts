/**
 * The DICOM attributes the readers use, by their keyword (PS3.6), as dicom-parser names them
 * ('x' + group + element). One table, so code says which attribute it reads and messages can name it.
 */
export const TAG = {
  MediaStorageSOPClassUID: 'x00020002',
  TransferSyntaxUID: 'x00020010',
  SOPClassUID: 'x00080016',
  SOPInstanceUID: 'x00080018',
  Modality: 'x00080060',
  CodeMeaning: 'x00080104',
  ReferencedSOPInstanceUID: 'x00081155',
  ReferencedFrameNumber: 'x00081160',
  SourceImageSequence: 'x00082112',
  DerivationImageSequence: 'x00089124',
  SeriesDescription: 'x0008103e',
  SliceThickness: 'x00180050',
  EchoNumbers: 'x00180086',
  SpacingBetweenSlices: 'x00180088',
  SeriesInstanceUID: 'x0020000e',
  ImagePositionPatient: 'x00200032',
  ImageOrientationPatient: 'x00200037',
  FrameOfReferenceUID: 'x00200052',
  TemporalPositionIdentifier: 'x00200100',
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
  SegmentationType: 'x00620001',
  SegmentSequence: 'x00620002',
  SegmentNumber: 'x00620004',
  SegmentLabel: 'x00620005',
  SegmentIdentificationSequence: 'x0062000a',
  ReferencedSegmentNumber: 'x0062000b',
  RecommendedDisplayCIELabValue: 'x0062000d',
  MaximumFractionalValue: 'x0062000e',
  SegmentedPropertyTypeCodeSequence: 'x0062000f',
  SegmentationFractionalType: 'x00620010',
  ReferencedFrameOfReferenceSequence: 'x30060010',
  StructureSetROISequence: 'x30060020',
  ROINumber: 'x30060022',
  ROIName: 'x30060026',
  ROIDisplayColor: 'x3006002a',
  ROIContourSequence: 'x30060039',
  ContourSequence: 'x30060040',
  ContourGeometricType: 'x30060042',
  ContourData: 'x30060050',
  RTROIObservationsSequence: 'x30060080',
  ReferencedROINumber: 'x30060084',
  RTROIInterpretedType: 'x300600a4',
  SharedFunctionalGroupsSequence: 'x52009229',
  PerFrameFunctionalGroupsSequence: 'x52009230',
  PixelData: 'x7fe00010',
} as const;

/** The Segmentation Storage SOP class (a DICOM SEG). */
export const SEG_SOP_CLASS = '1.2.840.10008.5.1.4.1.1.66.4';
/** The RT Structure Set Storage SOP class (an RTSTRUCT). */
export const RTSTRUCT_SOP_CLASS = '1.2.840.10008.5.1.4.1.1.481.3';

export type TagKeyword = keyof typeof TAG;

const KEYWORDS = new Map<string, TagKeyword>(Object.entries(TAG).map(([k, v]) => [v, k as TagKeyword]));

/** An attribute's keyword for a message (the tag itself when the table does not hold it). */
export function tagName(tag: string): string {
  return KEYWORDS.get(tag) ?? tag;
}
