import { TABLE_SIZE } from './transfer-function';

/**
 * Classification tables for one step length `d` (in voxels), from a TF table of RGBA per entry
 * with opacity authored per one-voxel step (transfer-function.ts).
 *
 * Extinction tau = -ln(1 - a). Pre-integrated (the paper's Eq. 7 and 8; Engel, Kraus and Ertl
 * 2001) with prefix integrals T(s) = ∫ tau and K(s) = ∫ tau·c over the value axis:
 *   alpha(sf, sb) = 1 - exp(-d (T(sb) - T(sf)) / (sb - sf)),  and 1 - exp(-tau d) when sf = sb;
 *   C(sf, sb)     = alpha · (K(sb) - K(sf)) / (T(sb) - T(sf)),  and alpha · c when sf = sb.
 * C is the segment's mean extinction-weighted colour times its opacity: the architecture's
 * d·ΔK/Δs to first order, but never brighter than its own opacity for thick segments.
 * Both tables hold colour premultiplied by opacity.
 */

const MAX_ALPHA = 0.999999;

function extinction(alpha: number): number {
  return -Math.log(1 - Math.min(alpha, MAX_ALPHA));
}

/** Post-classification with opacity correction: alpha_d = 1 - (1 - alpha)^d, colour premultiplied. */
export function postClassTable(tf: Float32Array, d: number, n = TABLE_SIZE): Float32Array {
  const out = new Float32Array(n * 4);
  for (let i = 0; i < n; i++) {
    const alpha = 1 - Math.pow(1 - Math.min(tf[4 * i + 3]!, MAX_ALPHA), d);
    out[4 * i] = tf[4 * i]! * alpha;
    out[4 * i + 1] = tf[4 * i + 1]! * alpha;
    out[4 * i + 2] = tf[4 * i + 2]! * alpha;
    out[4 * i + 3] = alpha;
  }
  return out;
}

/** The n × n pre-integration table, row = back sample, column = front sample; RGBA premultiplied. */
export function preintegrationTable(tf: Float32Array, d: number, n = TABLE_SIZE): Float32Array {
  // Prefix integrals over entries (trapezoids), in units of one entry.
  const T = new Float64Array(n);
  const K = new Float64Array(n * 3);
  let tauPrev = extinction(tf[3]!);
  for (let i = 1; i < n; i++) {
    const tau = extinction(tf[4 * i + 3]!);
    T[i] = T[i - 1]! + (tau + tauPrev) / 2;
    for (let ch = 0; ch < 3; ch++) {
      K[3 * i + ch] = K[3 * (i - 1) + ch]! + (tau * tf[4 * i + ch]! + tauPrev * tf[4 * (i - 1) + ch]!) / 2;
    }
    tauPrev = tau;
  }
  const out = new Float32Array(n * n * 4);
  for (let b = 0; b < n; b++) {
    for (let f = 0; f < n; f++) {
      const o = 4 * (b * n + f);
      if (f === b) {
        const alpha = 1 - Math.exp(-extinction(tf[4 * f + 3]!) * d);
        out[o] = tf[4 * f]! * alpha;
        out[o + 1] = tf[4 * f + 1]! * alpha;
        out[o + 2] = tf[4 * f + 2]! * alpha;
        out[o + 3] = alpha;
        continue;
      }
      const dT = T[b]! - T[f]!;
      const alpha = 1 - Math.exp((-d * dT) / (b - f));
      out[o + 3] = alpha;
      if (Math.abs(dT) > 1e-12) {
        for (let ch = 0; ch < 3; ch++) out[o + ch] = (alpha * (K[3 * b + ch]! - K[3 * f + ch]!)) / dT;
      }
    }
  }
  return out;
}
