/** The SVG namespace, for the layers drawn over views. */
export const SVG_NS = 'http://www.w3.org/2000/svg';

/** An SVG layer over a view, hidden from assistive technology (what it draws is said elsewhere). */
export function svgLayer(className: string): SVGSVGElement {
  const layer = document.createElementNS(SVG_NS, 'svg');
  layer.setAttribute('class', className);
  layer.setAttribute('aria-hidden', 'true');
  return layer;
}
