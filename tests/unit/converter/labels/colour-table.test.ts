import { describe, expect, it } from 'vitest';
import { parseColourTable } from '../../../../converter/labels/colour-table';

describe('label names files', () => {
  it('reads ITK-SNAP label descriptions', () => {
    const text = `################################################
# ITK-SnAP Label Description File
#    IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL
################################################
    0     0    0    0        0  0  0    "Clear Label"
    1   255    0    0        1  1  1    "Liver"
    2     0  255    0        1  1  1    "Left kidney"
`;
    const table = parseColourTable(text);
    expect(table.get(1)).toEqual({ name: 'Liver', colour: [255, 0, 0] });
    expect(table.get(2)).toEqual({ name: 'Left kidney', colour: [0, 255, 0] });
  });

  it('reads a 3D Slicer colour table', () => {
    const table = parseColourTable('# Color table file\n# 2 values\n1 spleen 157 108 162 255\n10 left_lung 197 165 145 255\n');
    expect(table.get(10)).toEqual({ name: 'left_lung', colour: [197, 165, 145] });
    expect(table.size).toBe(2);
  });

  it('reads JSON of value to name, with or without a colour', () => {
    const table = parseColourTable(
      '{"1": "liver", "2": {"name": "tumour", "colour": "#AA3322"}, "3": {"name": "cyst", "color": [1, 2, 3]}}',
    );
    expect(table.get(1)).toEqual({ name: 'liver' });
    expect(table.get(2)).toEqual({ name: 'tumour', colour: [170, 51, 34] });
    expect(table.get(3)).toEqual({ name: 'cyst', colour: [1, 2, 3] });
  });

  it('refuses what it cannot read, with the line or label that is wrong', () => {
    expect(() => parseColourTable('1 liver 300 0 0 255')).toThrow(/line 1: colour component 300/);
    expect(() => parseColourTable('liver is red')).toThrow(/line 1 of the label names file is neither ITK-SNAP/);
    expect(() => parseColourTable('{"1.5": "x"}')).toThrow(/not an integer label value/);
    expect(() => parseColourTable('{"1": {"colour": "#fff"}}')).toThrow(/label 1: give a name/);
    expect(() => parseColourTable('{"1": ')).toThrow(/not valid JSON/);
    expect(() => parseColourTable('# nothing\n')).toThrow(/names no label/);
  });
});
