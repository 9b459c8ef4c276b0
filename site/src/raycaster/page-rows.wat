;; A 16-bit gray montage page's rows, from inflated to codes and brick ranges, with WebAssembly SIMD
;; (page-rows.ts loads it; page-decode.ts says why). Every pointer is a byte offset into `memory`.
(module
  (memory (export "memory") 1)

  ;; PNG's row filter `f` undone in place over the `n` bytes at `row`, against the row above at
  ;; `prev` (zeros for the first), `bpp` bytes a pixel. 0 for a filter PNG has not, else 1.
  (func (export "unfilter") (param $f i32) (param $row i32) (param $prev i32) (param $n i32) (param $bpp i32) (result i32)
    (local $i i32) (local $a i32) (local $b i32) (local $c i32) (local $pa i32) (local $pb i32) (local $pc i32)
    (if (i32.eqz (local.get $f)) (then (return (i32.const 1))))
    (if (i32.eq (local.get $f) (i32.const 2))
      (then
        ;; Up: 16 bytes at a time, then the rest.
        (block $vectors
          (loop $next
            (br_if $vectors (i32.gt_u (i32.add (local.get $i) (i32.const 16)) (local.get $n)))
            (v128.store (i32.add (local.get $row) (local.get $i))
              (i8x16.add
                (v128.load (i32.add (local.get $row) (local.get $i)))
                (v128.load (i32.add (local.get $prev) (local.get $i)))))
            (local.set $i (i32.add (local.get $i) (i32.const 16)))
            (br $next)))
        (block $bytes
          (loop $next
            (br_if $bytes (i32.ge_u (local.get $i) (local.get $n)))
            (i32.store8 (i32.add (local.get $row) (local.get $i))
              (i32.add
                (i32.load8_u (i32.add (local.get $row) (local.get $i)))
                (i32.load8_u (i32.add (local.get $prev) (local.get $i)))))
            (local.set $i (i32.add (local.get $i) (i32.const 1)))
            (br $next)))
        (return (i32.const 1))))
    (if (i32.gt_u (local.get $f) (i32.const 4)) (then (return (i32.const 0))))
    ;; Sub, Avg and Paeth, a byte at a time: a is the byte bpp to the left, b the one above, c above-left.
    (block $bytes
      (loop $next
        (br_if $bytes (i32.ge_u (local.get $i) (local.get $n)))
        (local.set $a (i32.const 0))
        (local.set $c (i32.const 0))
        (if (i32.ge_u (local.get $i) (local.get $bpp))
          (then
            (local.set $a (i32.load8_u (i32.sub (i32.add (local.get $row) (local.get $i)) (local.get $bpp))))
            (local.set $c (i32.load8_u (i32.sub (i32.add (local.get $prev) (local.get $i)) (local.get $bpp))))))
        (local.set $b (i32.load8_u (i32.add (local.get $prev) (local.get $i))))
        (if (i32.eq (local.get $f) (i32.const 3))
          (then (local.set $a (i32.shr_u (i32.add (local.get $a) (local.get $b)) (i32.const 1))))
          (else
            (if (i32.eq (local.get $f) (i32.const 4))
              (then
                ;; Paeth: the neighbour nearest a + b − c, a before b before c on ties.
                (local.set $pa (i32.sub (local.get $b) (local.get $c)))
                (local.set $pb (i32.sub (local.get $a) (local.get $c)))
                (local.set $pc (i32.add (local.get $pa) (local.get $pb)))
                (local.set $pa (select (local.get $pa) (i32.sub (i32.const 0) (local.get $pa)) (i32.ge_s (local.get $pa) (i32.const 0))))
                (local.set $pb (select (local.get $pb) (i32.sub (i32.const 0) (local.get $pb)) (i32.ge_s (local.get $pb) (i32.const 0))))
                (local.set $pc (select (local.get $pc) (i32.sub (i32.const 0) (local.get $pc)) (i32.ge_s (local.get $pc) (i32.const 0))))
                (if (i32.eqz (i32.and (i32.le_u (local.get $pa) (local.get $pb)) (i32.le_u (local.get $pa) (local.get $pc))))
                  (then (local.set $a (select (local.get $b) (local.get $c) (i32.le_u (local.get $pb) (local.get $pc))))))))))
        (i32.store8 (i32.add (local.get $row) (local.get $i))
          (i32.add (i32.load8_u (i32.add (local.get $row) (local.get $i))) (local.get $a)))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $next)))
    (i32.const 1))

  ;; The `count` 16-bit samples at `from` (high byte first, as PNG stores them) to `to`, low byte
  ;; first (as the textures and a Uint16Array take them): 8 at a time, then the rest.
  (func $swap16 (param $from i32) (param $to i32) (param $count i32)
    (local $i i32) (local $end i32)
    (local.set $end (i32.shl (local.get $count) (i32.const 1)))
    (block $vectors
      (loop $next
        (br_if $vectors (i32.gt_u (i32.add (local.get $i) (i32.const 16)) (local.get $end)))
        (v128.store (i32.add (local.get $to) (local.get $i))
          (i8x16.shuffle 1 0 3 2 5 4 7 6 9 8 11 10 13 12 15 14
            (v128.load (i32.add (local.get $from) (local.get $i)))
            (v128.const i32x4 0 0 0 0)))
        (local.set $i (i32.add (local.get $i) (i32.const 16)))
        (br $next)))
    (block $pairs
      (loop $next
        (br_if $pairs (i32.ge_u (local.get $i) (local.get $end)))
        (i32.store8 (i32.add (local.get $to) (local.get $i)) (i32.load8_u (i32.add (local.get $from) (i32.add (local.get $i) (i32.const 1)))))
        (i32.store8 (i32.add (local.get $to) (i32.add (local.get $i) (i32.const 1))) (i32.load8_u (i32.add (local.get $from) (local.get $i))))
        (local.set $i (i32.add (local.get $i) (i32.const 2)))
        (br $next)))
  )

  ;; A row's `tiles` tiles of `nx` samples (high byte first) from `from`, each to its own place:
  ;; tile t's at `to` + t · `stride` samples, low byte first (swap16).
  (func (export "tiles16") (param $from i32) (param $to i32) (param $nx i32) (param $tiles i32) (param $stride i32)
    (local $t i32)
    (block $done
      (loop $next
        (br_if $done (i32.ge_u (local.get $t) (local.get $tiles)))
        (call $swap16
          (i32.add (local.get $from) (i32.shl (i32.mul (local.get $t) (local.get $nx)) (i32.const 1)))
          (i32.add (local.get $to) (i32.shl (i32.mul (local.get $t) (local.get $stride)) (i32.const 1)))
          (local.get $nx))
        (local.set $t (i32.add (local.get $t) (i32.const 1)))
        (br $next)))
  )

  ;; Per tile of a row (`tiles` runs of `nx` little-endian 16-bit codes, tile t's from `codes` + t ·
  ;; `stride` codes), per x brick of `size` voxels, the smallest and largest code the brick sees:
  ;; voxels b·size − 1 … b·size + size, clamped to the tile (occupancy.ts rowRanges). Written as
  ;; 16-bit values, ceil(nx / size) a tile, tile t's from `mins` and `maxs` + t · `outStride` values.
  (func (export "ranges16") (param $codes i32) (param $nx i32) (param $tiles i32) (param $stride i32) (param $size i32)
    (param $mins i32) (param $maxs i32) (param $outStride i32)
    (local $t i32) (local $base i32) (local $cx i32) (local $bx i32) (local $x i32) (local $end i32) (local $v i32)
    (local $lo i32) (local $hi i32) (local $vlo v128) (local $vhi v128) (local $out i32)
    (local.set $cx (i32.div_u (i32.sub (i32.add (local.get $nx) (local.get $size)) (i32.const 1)) (local.get $size)))
    (block $tilesDone
      (loop $tile
        (br_if $tilesDone (i32.ge_u (local.get $t) (local.get $tiles)))
        (local.set $base (i32.add (local.get $codes) (i32.shl (i32.mul (local.get $t) (local.get $stride)) (i32.const 1))))
        (local.set $bx (i32.const 0))
        (block $bricksDone
          (loop $brick
            (br_if $bricksDone (i32.ge_u (local.get $bx) (local.get $cx)))
            ;; The brick's own voxels x … end − 1, 8 at a time while 8 remain.
            (local.set $x (i32.mul (local.get $bx) (local.get $size)))
            (local.set $end (i32.add (local.get $x) (local.get $size)))
            (if (i32.gt_u (local.get $end) (local.get $nx)) (then (local.set $end (local.get $nx))))
            (local.set $vlo (v128.const i32x4 -1 -1 -1 -1))
            (local.set $vhi (v128.const i32x4 0 0 0 0))
            (block $vectors
              (loop $next
                (br_if $vectors (i32.gt_u (i32.add (local.get $x) (i32.const 8)) (local.get $end)))
                (local.set $vlo (i16x8.min_u (local.get $vlo) (v128.load (i32.add (local.get $base) (i32.shl (local.get $x) (i32.const 1))))))
                (local.set $vhi (i16x8.max_u (local.get $vhi) (v128.load (i32.add (local.get $base) (i32.shl (local.get $x) (i32.const 1))))))
                (local.set $x (i32.add (local.get $x) (i32.const 8)))
                (br $next)))
            ;; Across the lanes: halves, quarters, eighths.
            (local.set $vlo (i16x8.min_u (local.get $vlo) (i8x16.shuffle 8 9 10 11 12 13 14 15 0 1 2 3 4 5 6 7 (local.get $vlo) (local.get $vlo))))
            (local.set $vhi (i16x8.max_u (local.get $vhi) (i8x16.shuffle 8 9 10 11 12 13 14 15 0 1 2 3 4 5 6 7 (local.get $vhi) (local.get $vhi))))
            (local.set $vlo (i16x8.min_u (local.get $vlo) (i8x16.shuffle 4 5 6 7 0 1 2 3 4 5 6 7 0 1 2 3 (local.get $vlo) (local.get $vlo))))
            (local.set $vhi (i16x8.max_u (local.get $vhi) (i8x16.shuffle 4 5 6 7 0 1 2 3 4 5 6 7 0 1 2 3 (local.get $vhi) (local.get $vhi))))
            (local.set $vlo (i16x8.min_u (local.get $vlo) (i8x16.shuffle 2 3 0 1 2 3 0 1 2 3 0 1 2 3 0 1 (local.get $vlo) (local.get $vlo))))
            (local.set $vhi (i16x8.max_u (local.get $vhi) (i8x16.shuffle 2 3 0 1 2 3 0 1 2 3 0 1 2 3 0 1 (local.get $vhi) (local.get $vhi))))
            (local.set $lo (i16x8.extract_lane_u 0 (local.get $vlo)))
            (local.set $hi (i16x8.extract_lane_u 0 (local.get $vhi)))
            ;; The rest of the brick's voxels, then the voxel before it and the one after it.
            (block $scalars
              (loop $next
                (br_if $scalars (i32.ge_u (local.get $x) (local.get $end)))
                (local.set $v (i32.load16_u (i32.add (local.get $base) (i32.shl (local.get $x) (i32.const 1)))))
                (if (i32.lt_u (local.get $v) (local.get $lo)) (then (local.set $lo (local.get $v))))
                (if (i32.gt_u (local.get $v) (local.get $hi)) (then (local.set $hi (local.get $v))))
                (local.set $x (i32.add (local.get $x) (i32.const 1)))
                (br $next)))
            (if (i32.gt_u (local.get $bx) (i32.const 0))
              (then
                (local.set $v (i32.load16_u (i32.add (local.get $base)
                  (i32.shl (i32.sub (i32.mul (local.get $bx) (local.get $size)) (i32.const 1)) (i32.const 1)))))
                (if (i32.lt_u (local.get $v) (local.get $lo)) (then (local.set $lo (local.get $v))))
                (if (i32.gt_u (local.get $v) (local.get $hi)) (then (local.set $hi (local.get $v))))))
            (if (i32.lt_u (local.get $end) (local.get $nx))
              (then
                (local.set $v (i32.load16_u (i32.add (local.get $base) (i32.shl (local.get $end) (i32.const 1)))))
                (if (i32.lt_u (local.get $v) (local.get $lo)) (then (local.set $lo (local.get $v))))
                (if (i32.gt_u (local.get $v) (local.get $hi)) (then (local.set $hi (local.get $v))))))
            (local.set $out (i32.shl (i32.add (i32.mul (local.get $t) (local.get $outStride)) (local.get $bx)) (i32.const 1)))
            (i32.store16 (i32.add (local.get $mins) (local.get $out)) (local.get $lo))
            (i32.store16 (i32.add (local.get $maxs) (local.get $out)) (local.get $hi))
            (local.set $bx (i32.add (local.get $bx) (i32.const 1)))
            (br $brick)))
        (local.set $t (i32.add (local.get $t) (i32.const 1)))
        (br $tile)))
  )
)
