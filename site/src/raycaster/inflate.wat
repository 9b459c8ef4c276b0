;; DEFLATE (RFC 1951) inflated into memory the caller gives, a call at a time, with nothing
;; allocated (inflate.ts loads it and says why). Every pointer is a byte offset into `memory`.
;;
;; A call decodes from the input [in, inEnd) into [out, outEnd), with the bytes before `out` down
;; to `history` already inflated (a back-reference may reach them). It stops between symbols, when
;; the output has no room for the longest match (258 bytes), when fewer than 16 input bytes are left
;; (2,048 before a block header) and more input may come (`final` 0), or at the stream's end; the
;; bits already read stay in the bit buffer for the next call. `consumed` and `produced` say where
;; the input and the output got to. The input must be followed by 32 readable bytes (the bit
;; buffer reads ahead of what it uses; past the final input's end, a stream that is cut short reads
;; at most 8 bytes more before it is refused).
(module
  (memory (export "memory") 1)

  ;; Lengths 257..285: base and extra bits; distances 0..29: base and extra bits; the code length
  ;; code's order (RFC 1951, 3.2.5 and 3.2.7).
  (data (i32.const 0) "\03\00\04\00\05\00\06\00\07\00\08\00\09\00\0a\00\0b\00\0d\00\0f\00\11\00\13\00\17\00\1b\00\1f\00\23\00\2b\00\33\00\3b\00\43\00\53\00\63\00\73\00\83\00\a3\00\c3\00\e3\00\02\01")
  (data (i32.const 64) "\00\00\00\00\00\00\00\00\01\01\01\01\02\02\02\02\03\03\03\03\04\04\04\04\05\05\05\05\00")
  (data (i32.const 96) "\01\00\02\00\03\00\04\00\05\00\07\00\09\00\0d\00\11\00\19\00\21\00\31\00\41\00\61\00\81\00\c1\00\01\01\81\01\01\02\01\03\01\04\01\06\01\08\01\0c\01\10\01\18\01\20\01\30\01\40\01\60")
  (data (i32.const 160) "\00\00\00\00\01\01\02\02\03\03\04\04\05\05\06\06\07\07\08\08\09\09\0a\0a\0b\0b\0c\0c\0d\0d")
  (data (i32.const 192) "\10\11\12\00\08\07\09\06\0a\05\0b\04\0c\03\0d\02\0e\01\0f")

  ;; Code lengths being read (320 bytes at 256). Tables of 4,864 bytes from 1,024: a 1,024-entry
  ;; lookup by the next 10 bits (symbol << 4 | length; 0 for a longer code), the count of codes of
  ;; each length (16 × u16 at +4096), the symbols in code order (320 × u16 at +4128) and a scratch
  ;; of offsets (16 × u16 at +4768).
  (global $LENS i32 (i32.const 256))
  (global $T_LIT i32 (i32.const 1024))
  (global $T_DIST i32 (i32.const 5888))
  (global $T_CL i32 (i32.const 10752))
  (global $T_FLIT i32 (i32.const 15616))
  (global $T_FDIST i32 (i32.const 20480))
  ;; Where the caller's buffers may start.
  (global (export "heap") i32 (i32.const 32768))

  (global $bb (mut i64) (i64.const 0))
  (global $bc (mut i32) (i32.const 0))
  (global $inp (mut i32) (i32.const 0))
  (global $outp (mut i32) (i32.const 0))
  ;; 0: a block header next, 1: in a Huffman block, 2: in a stored block, 3: the stream is over.
  (global $state (mut i32) (i32.const 0))
  (global $last (mut i32) (i32.const 0))
  (global $stored (mut i32) (i32.const 0))
  (global $tl (mut i32) (i32.const 0))
  (global $td (mut i32) (i32.const 0))

  (func (export "consumed") (result i32) (global.get $inp))
  (func (export "produced") (result i32) (global.get $outp))

  ;; At least 56 bits in the buffer, without a branch: 8 bytes read at the first one not yet held,
  ;; and as many whole bytes counted as fit. The bits above the count are then the next byte's
  ;; own, which the next refill writes again over themselves.
  (func $refill
    (global.set $bb (i64.or (global.get $bb) (i64.shl (i64.load (global.get $inp)) (i64.extend_i32_u (global.get $bc)))))
    (global.set $inp (i32.add (global.get $inp) (i32.shr_u (i32.sub (i32.const 63) (global.get $bc)) (i32.const 3))))
    (global.set $bc (i32.or (global.get $bc) (i32.const 56))))

  ;; The next `n` bits (n ≤ 16, already in the buffer), taken.
  (func $bits (param $n i32) (result i32)
    (local $v i32)
    (local.set $v (i32.and (i32.wrap_i64 (global.get $bb)) (i32.sub (i32.shl (i32.const 1) (local.get $n)) (i32.const 1))))
    (global.set $bb (i64.shr_u (global.get $bb) (i64.extend_i32_u (local.get $n))))
    (global.set $bc (i32.sub (global.get $bc) (local.get $n)))
    (local.get $v))

  ;; The table at `t` from the `n` code lengths at `lens`: 1, or 0 for lengths that make no prefix
  ;; code (over-subscribed, or incomplete but for a single code of one bit, as zlib allows).
  (func $build (param $lens i32) (param $n i32) (param $t i32) (result i32)
    (local $i i32) (local $len i32) (local $left i32) (local $max i32) (local $code i32)
    (local $idx i32) (local $k i32) (local $rev i32) (local $sym i32) (local $at i32)
    (memory.fill (i32.add (local.get $t) (i32.const 4096)) (i32.const 0) (i32.const 32))
    (block $done (loop $count
      (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
      (local.set $at (i32.add (i32.add (local.get $t) (i32.const 4096))
        (i32.shl (i32.load8_u (i32.add (local.get $lens) (local.get $i))) (i32.const 1))))
      (i32.store16 (local.get $at) (i32.add (i32.load16_u (local.get $at)) (i32.const 1)))
      (local.set $i (i32.add (local.get $i) (i32.const 1)))
      (br $count)))
    (i32.store16 (i32.add (local.get $t) (i32.const 4096)) (i32.const 0))
    ;; Room left at each length, and the offsets of each length's symbols.
    (local.set $left (i32.const 1))
    (i32.store16 (i32.add (local.get $t) (i32.const 4770)) (i32.const 0))
    (local.set $len (i32.const 1))
    (block $done (loop $lengths
      (br_if $done (i32.gt_u (local.get $len) (i32.const 15)))
      (local.set $k (i32.load16_u (i32.add (i32.add (local.get $t) (i32.const 4096)) (i32.shl (local.get $len) (i32.const 1)))))
      (if (local.get $k) (then (local.set $max (local.get $len))))
      (local.set $left (i32.sub (i32.shl (local.get $left) (i32.const 1)) (local.get $k)))
      (if (i32.lt_s (local.get $left) (i32.const 0)) (then (return (i32.const 0))))
      (if (i32.lt_u (local.get $len) (i32.const 15))
        (then (i32.store16 (i32.add (i32.add (local.get $t) (i32.const 4768)) (i32.shl (i32.add (local.get $len) (i32.const 1)) (i32.const 1)))
          (i32.add (i32.load16_u (i32.add (i32.add (local.get $t) (i32.const 4768)) (i32.shl (local.get $len) (i32.const 1)))) (local.get $k)))))
      (local.set $len (i32.add (local.get $len) (i32.const 1)))
      (br $lengths)))
    (if (i32.and (i32.gt_s (local.get $left) (i32.const 0)) (i32.gt_u (local.get $max) (i32.const 1))) (then (return (i32.const 0))))
    ;; The symbols in code order: by length, then by value.
    (local.set $i (i32.const 0))
    (block $done (loop $sort
      (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
      (local.set $len (i32.load8_u (i32.add (local.get $lens) (local.get $i))))
      (if (local.get $len)
        (then
          (local.set $at (i32.add (i32.add (local.get $t) (i32.const 4768)) (i32.shl (local.get $len) (i32.const 1))))
          (local.set $k (i32.load16_u (local.get $at)))
          (i32.store16 (i32.add (i32.add (local.get $t) (i32.const 4128)) (i32.shl (local.get $k) (i32.const 1))) (local.get $i))
          (i32.store16 (local.get $at) (i32.add (local.get $k) (i32.const 1)))))
      (local.set $i (i32.add (local.get $i) (i32.const 1)))
      (br $sort)))
    ;; The lookup: each code of up to 10 bits, bit-reversed (codes are sent first bit first), at
    ;; every entry whose low bits it is.
    (memory.fill (local.get $t) (i32.const 0) (i32.const 4096))
    (local.set $code (i32.const 0))
    (local.set $idx (i32.const 0))
    (local.set $len (i32.const 1))
    (block $done (loop $lengths
      (br_if $done (i32.gt_u (local.get $len) (i32.const 10)))
      (local.set $k (i32.load16_u (i32.add (i32.add (local.get $t) (i32.const 4096)) (i32.shl (local.get $len) (i32.const 1)))))
      (block $next (loop $codes
        (br_if $next (i32.eqz (local.get $k)))
        (local.set $sym (i32.load16_u (i32.add (i32.add (local.get $t) (i32.const 4128)) (i32.shl (local.get $idx) (i32.const 1)))))
        ;; The code's bits reversed.
        (local.set $rev (i32.const 0))
        (local.set $i (i32.const 0))
        (block $reversed (loop $bit
          (br_if $reversed (i32.ge_u (local.get $i) (local.get $len)))
          (local.set $rev (i32.or (i32.shl (local.get $rev) (i32.const 1))
            (i32.and (i32.shr_u (local.get $code) (local.get $i)) (i32.const 1))))
          (local.set $i (i32.add (local.get $i) (i32.const 1)))
          (br $bit)))
        (block $filled (loop $fill
          (br_if $filled (i32.ge_u (local.get $rev) (i32.const 1024)))
          (i32.store (i32.add (local.get $t) (i32.shl (local.get $rev) (i32.const 2)))
            (i32.or (i32.shl (local.get $sym) (i32.const 4)) (local.get $len)))
          (local.set $rev (i32.add (local.get $rev) (i32.shl (i32.const 1) (local.get $len))))
          (br $fill)))
        (local.set $code (i32.add (local.get $code) (i32.const 1)))
        (local.set $idx (i32.add (local.get $idx) (i32.const 1)))
        (local.set $k (i32.sub (local.get $k) (i32.const 1)))
        (br $codes)))
      (local.set $code (i32.shl (local.get $code) (i32.const 1)))
      (local.set $len (i32.add (local.get $len) (i32.const 1)))
      (br $lengths)))
    (i32.const 1))

  ;; The next symbol by table `t` (at least 15 bits in the buffer), taken; -1 for none.
  (func $decode (param $t i32) (result i32)
    (local $e i32) (local $len i32) (local $code i32) (local $first i32) (local $index i32) (local $count i32)
    (local.set $e (i32.load (i32.add (local.get $t) (i32.shl (i32.and (i32.wrap_i64 (global.get $bb)) (i32.const 1023)) (i32.const 2)))))
    (if (local.get $e)
      (then
        (local.set $len (i32.and (local.get $e) (i32.const 15)))
        (global.set $bb (i64.shr_u (global.get $bb) (i64.extend_i32_u (local.get $len))))
        (global.set $bc (i32.sub (global.get $bc) (local.get $len)))
        (return (i32.shr_u (local.get $e) (i32.const 4)))))
    ;; A longer code, a bit at a time (canonical decoding).
    (local.set $len (i32.const 1))
    (block $none (loop $bit
      (br_if $none (i32.gt_u (local.get $len) (i32.const 15)))
      (local.set $code (i32.or (local.get $code)
        (i32.and (i32.wrap_i64 (i64.shr_u (global.get $bb) (i64.extend_i32_u (i32.sub (local.get $len) (i32.const 1))))) (i32.const 1))))
      (local.set $count (i32.load16_u (i32.add (i32.add (local.get $t) (i32.const 4096)) (i32.shl (local.get $len) (i32.const 1)))))
      (if (i32.lt_s (i32.sub (local.get $code) (local.get $first)) (local.get $count))
        (then
          (global.set $bb (i64.shr_u (global.get $bb) (i64.extend_i32_u (local.get $len))))
          (global.set $bc (i32.sub (global.get $bc) (local.get $len)))
          (return (i32.load16_u (i32.add (i32.add (local.get $t) (i32.const 4128))
            (i32.shl (i32.add (local.get $index) (i32.sub (local.get $code) (local.get $first))) (i32.const 1)))))))
      (local.set $index (i32.add (local.get $index) (local.get $count)))
      (local.set $first (i32.shl (i32.add (local.get $first) (local.get $count)) (i32.const 1)))
      (local.set $code (i32.shl (local.get $code) (i32.const 1)))
      (local.set $len (i32.add (local.get $len) (i32.const 1)))
      (br $bit)))
    (i32.const -1))

  ;; A dynamic block's code lengths read and its two tables built: 1, or 0 for a damaged header.
  (func $dynamic (result i32)
    (local $hlit i32) (local $hdist i32) (local $hclen i32) (local $i i32) (local $n i32)
    (local $sym i32) (local $prev i32) (local $rep i32)
    (call $refill)
    (local.set $hlit (i32.add (call $bits (i32.const 5)) (i32.const 257)))
    (local.set $hdist (i32.add (call $bits (i32.const 5)) (i32.const 1)))
    (local.set $hclen (i32.add (call $bits (i32.const 4)) (i32.const 4)))
    (if (i32.or (i32.gt_u (local.get $hlit) (i32.const 286)) (i32.gt_u (local.get $hdist) (i32.const 30))) (then (return (i32.const 0))))
    (memory.fill (global.get $LENS) (i32.const 0) (i32.const 19))
    (block $done (loop $cl
      (br_if $done (i32.ge_u (local.get $i) (local.get $hclen)))
      (call $refill)
      (i32.store8 (i32.add (global.get $LENS) (i32.load8_u (i32.add (i32.const 192) (local.get $i)))) (call $bits (i32.const 3)))
      (local.set $i (i32.add (local.get $i) (i32.const 1)))
      (br $cl)))
    (if (i32.eqz (call $build (global.get $LENS) (i32.const 19) (global.get $T_CL))) (then (return (i32.const 0))))
    (local.set $n (i32.add (local.get $hlit) (local.get $hdist)))
    (local.set $i (i32.const 0))
    (block $done (loop $lengths
      (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
      (call $refill)
      (local.set $sym (call $decode (global.get $T_CL)))
      (if (i32.lt_s (local.get $sym) (i32.const 0)) (then (return (i32.const 0))))
      (if (i32.lt_u (local.get $sym) (i32.const 16))
        (then
          (i32.store8 (i32.add (global.get $LENS) (local.get $i)) (local.get $sym))
          (local.set $i (i32.add (local.get $i) (i32.const 1)))
          (br $lengths)))
      (local.set $prev (i32.const 0))
      (if (i32.eq (local.get $sym) (i32.const 16))
        (then
          (if (i32.eqz (local.get $i)) (then (return (i32.const 0))))
          (local.set $prev (i32.load8_u (i32.sub (i32.add (global.get $LENS) (local.get $i)) (i32.const 1))))
          (local.set $rep (i32.add (call $bits (i32.const 2)) (i32.const 3))))
        (else
          (if (i32.eq (local.get $sym) (i32.const 17))
            (then (local.set $rep (i32.add (call $bits (i32.const 3)) (i32.const 3))))
            (else (local.set $rep (i32.add (call $bits (i32.const 7)) (i32.const 11)))))))
      (if (i32.gt_u (i32.add (local.get $i) (local.get $rep)) (local.get $n)) (then (return (i32.const 0))))
      (memory.fill (i32.add (global.get $LENS) (local.get $i)) (local.get $prev) (local.get $rep))
      (local.set $i (i32.add (local.get $i) (local.get $rep)))
      (br $lengths)))
    ;; No end-of-block code: no way out of the block.
    (if (i32.eqz (i32.load8_u (i32.add (global.get $LENS) (i32.const 256)))) (then (return (i32.const 0))))
    (if (i32.eqz (call $build (global.get $LENS) (local.get $hlit) (global.get $T_LIT))) (then (return (i32.const 0))))
    (call $build (i32.add (global.get $LENS) (local.get $hlit)) (local.get $hdist) (global.get $T_DIST)))

  ;; A new stream: no bits held, a block header next, the fixed tables made (RFC 1951, 3.2.6; 32
  ;; distance codes, as zlib makes them, so that the set is complete and 30 and 31 are refused).
  (func (export "reset")
    (global.set $bb (i64.const 0))
    (global.set $bc (i32.const 0))
    (global.set $state (i32.const 0))
    (global.set $last (i32.const 0))
    (memory.fill (global.get $LENS) (i32.const 8) (i32.const 144))
    (memory.fill (i32.add (global.get $LENS) (i32.const 144)) (i32.const 9) (i32.const 112))
    (memory.fill (i32.add (global.get $LENS) (i32.const 256)) (i32.const 7) (i32.const 24))
    (memory.fill (i32.add (global.get $LENS) (i32.const 280)) (i32.const 8) (i32.const 8))
    (drop (call $build (global.get $LENS) (i32.const 288) (global.get $T_FLIT)))
    (memory.fill (global.get $LENS) (i32.const 5) (i32.const 32))
    (drop (call $build (global.get $LENS) (i32.const 32) (global.get $T_FDIST))))

  ;; Inflates as the module's header says. 1: the stream is over; 0: more input or output room
  ;; is wanted; below 0, the stream is damaged (-1 a block type 3, -2 a stored block's length, -3 a
  ;; dynamic block's header, -4 a symbol no code has, -5 a distance before the history, -6 input
  ;; read past its end).
  (func (export "run") (param $in i32) (param $inEnd i32) (param $final i32) (param $out i32) (param $outEnd i32) (param $history i32) (result i32)
    (local $sym i32) (local $len i32) (local $dist i32) (local $e i32) (local $n i32) (local $src i32) (local $end i32)
    (global.set $inp (local.get $in))
    (global.set $outp (local.get $out))
    (loop $main
      (if (i32.eq (global.get $state) (i32.const 3)) (then (return (i32.const 1))))
      (if (i32.eqz (global.get $state))
        (then
          (if (i32.and (i32.eqz (local.get $final)) (i32.lt_s (i32.sub (local.get $inEnd) (global.get $inp)) (i32.const 2048)))
            (then (return (i32.const 0))))
          (if (i32.gt_s (global.get $inp) (i32.add (local.get $inEnd) (i32.const 8))) (then (return (i32.const -6))))
          (call $refill)
          (global.set $last (call $bits (i32.const 1)))
          (local.set $n (call $bits (i32.const 2)))
          (if (i32.eqz (local.get $n))
            (then
              ;; Stored: to the byte, then LEN and its complement.
              (drop (call $bits (i32.and (global.get $bc) (i32.const 7))))
              (call $refill)
              (global.set $stored (call $bits (i32.const 16)))
              (if (i32.ne (i32.xor (global.get $stored) (call $bits (i32.const 16))) (i32.const 0xffff)) (then (return (i32.const -2))))
              (global.set $state (i32.const 2))))
          (if (i32.eq (local.get $n) (i32.const 1))
            (then
              (global.set $tl (global.get $T_FLIT))
              (global.set $td (global.get $T_FDIST))
              (global.set $state (i32.const 1))))
          (if (i32.eq (local.get $n) (i32.const 2))
            (then
              (if (i32.eqz (call $dynamic)) (then (return (i32.const -3))))
              (global.set $tl (global.get $T_LIT))
              (global.set $td (global.get $T_DIST))
              (global.set $state (i32.const 1))))
          (if (i32.eq (local.get $n) (i32.const 3)) (then (return (i32.const -1))))))
      (if (i32.eq (global.get $state) (i32.const 2))
        (then
          ;; The bytes of a stored block already in the bit buffer, then straight from the input.
          (block $held (loop $byte
            (br_if $held (i32.or (i32.eqz (global.get $stored)) (i32.lt_u (global.get $bc) (i32.const 8))))
            (br_if $held (i32.ge_u (global.get $outp) (local.get $outEnd)))
            (i32.store8 (global.get $outp) (call $bits (i32.const 8)))
            (global.set $outp (i32.add (global.get $outp) (i32.const 1)))
            (global.set $stored (i32.sub (global.get $stored) (i32.const 1)))
            (br $byte)))
          (if (i32.and (i32.eqz (global.get $bc)) (i32.gt_s (i32.sub (local.get $inEnd) (global.get $inp)) (i32.const 0)))
            (then
              (local.set $n (global.get $stored))
              (if (i32.gt_u (local.get $n) (i32.sub (local.get $inEnd) (global.get $inp))) (then (local.set $n (i32.sub (local.get $inEnd) (global.get $inp)))))
              (if (i32.gt_u (local.get $n) (i32.sub (local.get $outEnd) (global.get $outp))) (then (local.set $n (i32.sub (local.get $outEnd) (global.get $outp)))))
              ;; (The buffer's bits above its count are the bytes at the input's position: taken
              ;; here, so the buffer is emptied.)
              (global.set $bb (i64.const 0))
              (memory.copy (global.get $outp) (global.get $inp) (local.get $n))
              (global.set $outp (i32.add (global.get $outp) (local.get $n)))
              (global.set $inp (i32.add (global.get $inp) (local.get $n)))
              (global.set $stored (i32.sub (global.get $stored) (local.get $n)))))
          (if (global.get $stored) (then (return (i32.const 0))))
          (global.set $state (select (i32.const 3) (i32.const 0) (global.get $last)))
          (br $main)))
      ;; A Huffman block, a symbol at a time while there is room and input.
      (block $stop (loop $symbols
        (br_if $stop (i32.lt_s (i32.sub (local.get $outEnd) (global.get $outp)) (i32.const 258)))
        (br_if $stop (i32.and (i32.eqz (local.get $final)) (i32.lt_s (i32.sub (local.get $inEnd) (global.get $inp)) (i32.const 16))))
        (if (i32.gt_s (global.get $inp) (i32.add (local.get $inEnd) (i32.const 8))) (then (return (i32.const -6))))
        (call $refill)
        ;; The table's lookup inline; a longer code through $decode.
        (local.set $e (i32.load (i32.add (global.get $tl) (i32.shl (i32.and (i32.wrap_i64 (global.get $bb)) (i32.const 1023)) (i32.const 2)))))
        (if (local.get $e)
          (then
            (local.set $len (i32.and (local.get $e) (i32.const 15)))
            (global.set $bb (i64.shr_u (global.get $bb) (i64.extend_i32_u (local.get $len))))
            (global.set $bc (i32.sub (global.get $bc) (local.get $len)))
            (local.set $sym (i32.shr_u (local.get $e) (i32.const 4))))
          (else (local.set $sym (call $decode (global.get $tl)))))
        (if (i32.lt_u (local.get $sym) (i32.const 256))
          (then
            (i32.store8 (global.get $outp) (local.get $sym))
            (global.set $outp (i32.add (global.get $outp) (i32.const 1)))
            (br $symbols)))
        (if (i32.eq (local.get $sym) (i32.const 256))
          (then
            (global.set $state (select (i32.const 3) (i32.const 0) (global.get $last)))
            (br $main)))
        (local.set $sym (i32.sub (local.get $sym) (i32.const 257)))
        (if (i32.ge_u (local.get $sym) (i32.const 29)) (then (return (i32.const -4))))
        (local.set $len (i32.add (i32.load16_u (i32.shl (local.get $sym) (i32.const 1)))
          (call $bits (i32.load8_u (i32.add (i32.const 64) (local.get $sym))))))
        ;; (56 bits held: at most 15 + 5 are gone, and 15 + 13 more are enough for the distance.)
        (local.set $sym (call $decode (global.get $td)))
        (if (i32.ge_u (local.get $sym) (i32.const 30)) (then (return (i32.const -4))))
        (local.set $dist (i32.add (i32.load16_u (i32.add (i32.const 96) (i32.shl (local.get $sym) (i32.const 1))))
          (call $bits (i32.load8_u (i32.add (i32.const 160) (local.get $sym))))))
        (if (i32.gt_u (local.get $dist) (i32.sub (global.get $outp) (local.get $history))) (then (return (i32.const -5))))
        (local.set $src (i32.sub (global.get $outp) (local.get $dist)))
        (if (i32.eq (local.get $dist) (i32.const 1))
          (then (memory.fill (global.get $outp) (i32.load8_u (local.get $src)) (local.get $len)))
          (else
            (if (i32.ge_u (local.get $dist) (local.get $len))
              (then (memory.copy (global.get $outp) (local.get $src) (local.get $len)))
              (else
                ;; An overlapping copy repeats its last `dist` bytes, a byte at a time.
                (local.set $end (i32.add (global.get $outp) (local.get $len)))
                (local.set $n (global.get $outp))
                (block $copied (loop $copy
                  (br_if $copied (i32.ge_u (local.get $n) (local.get $end)))
                  (i32.store8 (local.get $n) (i32.load8_u (i32.sub (local.get $n) (local.get $dist))))
                  (local.set $n (i32.add (local.get $n) (i32.const 1)))
                  (br $copy)))))))
        (global.set $outp (i32.add (global.get $outp) (local.get $len)))
        (br $symbols)))
      (return (i32.const 0)))
    (i32.const 0))
)
