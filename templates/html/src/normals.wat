;; The arithmetic of normals.js as WebAssembly: the same sums in the same order, so the result is the
;; one of the JavaScript it replaced to the last bit, but with no warm-up (JavaScript runs a long loop
;; in its slow tiers until the optimising compiler, which shares the CPU with everything else, is done;
;; WebAssembly is compiled before it runs). Assembled by the build (templates/html/build.mjs, wabt).
;;
;; Memory (all addresses in bytes, laid out by normals.js; fresh memory is zero):
;;   positions of part p : u16 grid coordinates, `stride` values per vertex, x y z first
;;   indices of part p   : u32, the part's own vertex numbers
;;   sums                : f32 x3 per vertex of the level (part p's vertices from `base`): face sums
;;   ring                : i32 per vertex: XOR of the hashes of its neighbours, 0 where the ring closes
;;   out                 : f32 x3 per vertex: the unit normals
;;   open                : 16 bytes per open vertex: its level vertex number, then its grid x, y, z (i32)
;;   table               : 12 bytes per hash slot: x | y << 16, z + 1 (0: empty), weld number
;;   welded              : f64 x3 per weld number: the sum over its copies
(module
  (memory (export "memory") 1)

  ;; Each face's cross product (twice its area) added at its three corners; the hashes of a corner's
  ;; two neighbours XORed into its ring.
  (func (export "faceSums") (param $pos i32) (param $stride i32) (param $idx i32) (param $end i32)
    (param $base i32) (param $sums i32) (param $ring i32)
    (local $row i32) (local $ia i32) (local $ib i32) (local $ic i32)
    (local $a i32) (local $b i32) (local $c i32) (local $s i32) (local $r i32)
    (local $ha i32) (local $hb i32) (local $hc i32)
    (local $ax i32) (local $ay i32) (local $az i32) (local $ux f64) (local $uy f64) (local $uz f64)
    (local $vx f64) (local $vy f64) (local $vz f64) (local $nx f64) (local $ny f64) (local $nz f64)
    (local.set $row (i32.shl (local.get $stride) (i32.const 1)))
    (block $done
      (br_if $done (i32.ge_u (local.get $idx) (local.get $end)))
      (loop $face
        (local.set $ia (i32.load (local.get $idx)))
        (local.set $ib (i32.load offset=4 (local.get $idx)))
        (local.set $ic (i32.load offset=8 (local.get $idx)))
        (local.set $a (i32.add (local.get $pos) (i32.mul (local.get $ia) (local.get $row))))
        (local.set $b (i32.add (local.get $pos) (i32.mul (local.get $ib) (local.get $row))))
        (local.set $c (i32.add (local.get $pos) (i32.mul (local.get $ic) (local.get $row))))
        (local.set $ax (i32.load16_u (local.get $a)))
        (local.set $ay (i32.load16_u offset=2 (local.get $a)))
        (local.set $az (i32.load16_u offset=4 (local.get $a)))
        (local.set $ux (f64.convert_i32_s (i32.sub (i32.load16_u (local.get $b)) (local.get $ax))))
        (local.set $uy (f64.convert_i32_s (i32.sub (i32.load16_u offset=2 (local.get $b)) (local.get $ay))))
        (local.set $uz (f64.convert_i32_s (i32.sub (i32.load16_u offset=4 (local.get $b)) (local.get $az))))
        (local.set $vx (f64.convert_i32_s (i32.sub (i32.load16_u (local.get $c)) (local.get $ax))))
        (local.set $vy (f64.convert_i32_s (i32.sub (i32.load16_u offset=2 (local.get $c)) (local.get $ay))))
        (local.set $vz (f64.convert_i32_s (i32.sub (i32.load16_u offset=4 (local.get $c)) (local.get $az))))
        (local.set $nx (f64.sub (f64.mul (local.get $uy) (local.get $vz)) (f64.mul (local.get $uz) (local.get $vy))))
        (local.set $ny (f64.sub (f64.mul (local.get $uz) (local.get $vx)) (f64.mul (local.get $ux) (local.get $vz))))
        (local.set $nz (f64.sub (f64.mul (local.get $ux) (local.get $vy)) (f64.mul (local.get $uy) (local.get $vx))))
        ;; from here on, level vertex numbers; each sum is rounded to f32 as a Float32Array store rounds it
        (local.set $ia (i32.add (local.get $ia) (local.get $base)))
        (local.set $ib (i32.add (local.get $ib) (local.get $base)))
        (local.set $ic (i32.add (local.get $ic) (local.get $base)))
        (local.set $ha (i32.mul (i32.add (local.get $ia) (i32.const 1)) (i32.const 0x9e3779b1)))
        (local.set $hb (i32.mul (i32.add (local.get $ib) (i32.const 1)) (i32.const 0x9e3779b1)))
        (local.set $hc (i32.mul (i32.add (local.get $ic) (i32.const 1)) (i32.const 0x9e3779b1)))
        (local.set $s (i32.add (local.get $sums) (i32.mul (local.get $ia) (i32.const 12))))
        (f32.store (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load (local.get $s))) (local.get $nx))))
        (f32.store offset=4 (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load offset=4 (local.get $s))) (local.get $ny))))
        (f32.store offset=8 (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load offset=8 (local.get $s))) (local.get $nz))))
        (local.set $s (i32.add (local.get $sums) (i32.mul (local.get $ib) (i32.const 12))))
        (f32.store (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load (local.get $s))) (local.get $nx))))
        (f32.store offset=4 (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load offset=4 (local.get $s))) (local.get $ny))))
        (f32.store offset=8 (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load offset=8 (local.get $s))) (local.get $nz))))
        (local.set $s (i32.add (local.get $sums) (i32.mul (local.get $ic) (i32.const 12))))
        (f32.store (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load (local.get $s))) (local.get $nx))))
        (f32.store offset=4 (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load offset=4 (local.get $s))) (local.get $ny))))
        (f32.store offset=8 (local.get $s)
          (f32.demote_f64 (f64.add (f64.promote_f32 (f32.load offset=8 (local.get $s))) (local.get $nz))))
        (local.set $r (i32.add (local.get $ring) (i32.shl (local.get $ia) (i32.const 2))))
        (i32.store (local.get $r) (i32.xor (i32.load (local.get $r)) (i32.xor (local.get $hb) (local.get $hc))))
        (local.set $r (i32.add (local.get $ring) (i32.shl (local.get $ib) (i32.const 2))))
        (i32.store (local.get $r) (i32.xor (i32.load (local.get $r)) (i32.xor (local.get $hc) (local.get $ha))))
        (local.set $r (i32.add (local.get $ring) (i32.shl (local.get $ic) (i32.const 2))))
        (i32.store (local.get $r) (i32.xor (i32.load (local.get $r)) (i32.xor (local.get $ha) (local.get $hb))))
        (local.set $idx (i32.add (local.get $idx) (i32.const 12)))
        (br_if $face (i32.lt_u (local.get $idx) (local.get $end))))))

  ;; The f32 x3 vector at $from, normalised (in f64, rounded to f32) into $to; (0, 0, 1) when it is zero.
  (func $normalise (param $from i32) (param $to i32)
    (local $x f64) (local $y f64) (local $z f64) (local $length f64)
    (local.set $x (f64.promote_f32 (f32.load (local.get $from))))
    (local.set $y (f64.promote_f32 (f32.load offset=4 (local.get $from))))
    (local.set $z (f64.promote_f32 (f32.load offset=8 (local.get $from))))
    (local.set $length (f64.sqrt (f64.add (f64.add (f64.mul (local.get $x) (local.get $x))
      (f64.mul (local.get $y) (local.get $y))) (f64.mul (local.get $z) (local.get $z)))))
    (if (f64.gt (local.get $length) (f64.const 0))
      (then
        (f32.store (local.get $to) (f32.demote_f64 (f64.div (local.get $x) (local.get $length))))
        (f32.store offset=4 (local.get $to) (f32.demote_f64 (f64.div (local.get $y) (local.get $length))))
        (f32.store offset=8 (local.get $to) (f32.demote_f64 (f64.div (local.get $z) (local.get $length)))))
      (else
        (f32.store (local.get $to) (f32.const 0))
        (f32.store offset=4 (local.get $to) (f32.const 0))
        (f32.store offset=8 (local.get $to) (f32.const 1)))))

  ;; The $n vertices of one part (level numbers $base ...): a closed one's sum normalised into out; an
  ;; open one listed at $open (number and grid point). Returns the address past the list's last entry.
  (func (export "closeRings") (param $pos i32) (param $stride i32) (param $base i32) (param $n i32)
    (param $sums i32) (param $ring i32) (param $out i32) (param $open i32) (result i32)
    (local $i i32) (local $g i32) (local $p i32)
    (block $done
      (br_if $done (i32.eqz (local.get $n)))
      (loop $vertex
        (local.set $g (i32.add (local.get $base) (local.get $i)))
        (if (i32.eqz (i32.load (i32.add (local.get $ring) (i32.shl (local.get $g) (i32.const 2)))))
          (then
            (call $normalise (i32.add (local.get $sums) (i32.mul (local.get $g) (i32.const 12)))
              (i32.add (local.get $out) (i32.mul (local.get $g) (i32.const 12)))))
          (else
            (local.set $p (i32.add (local.get $pos)
              (i32.mul (local.get $i) (i32.shl (local.get $stride) (i32.const 1)))))
            (i32.store (local.get $open) (local.get $g))
            (i32.store offset=4 (local.get $open) (i32.load16_u (local.get $p)))
            (i32.store offset=8 (local.get $open) (i32.load16_u offset=2 (local.get $p)))
            (i32.store offset=12 (local.get $open) (i32.load16_u offset=4 (local.get $p)))
            (local.set $open (i32.add (local.get $open) (i32.const 16)))))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br_if $vertex (i32.lt_u (local.get $i) (local.get $n)))))
    (local.get $open))

  ;; Weld the listed open vertices ($open ... $end) by grid point: each gets the sum over the copies at
  ;; its point (in f64, in list order, then rounded to f32), normalised into out. $table has $mask + 1
  ;; zeroed slots (a power of two, at least twice the list); $welded room for a sum per entry, zeroed.
  (func (export "weldOpen") (param $open i32) (param $end i32) (param $table i32) (param $mask i32)
    (param $welded i32) (param $sums i32) (param $out i32)
    (local $e i32) (local $x i32) (local $y i32) (local $z i32) (local $xy i32) (local $slot i32)
    (local $at i32) (local $count i32) (local $w i32) (local $s i32)
    (if (i32.ge_u (local.get $open) (local.get $end)) (then (return)))
    (local.set $e (local.get $open))
    (loop $entry
      (local.set $x (i32.load offset=4 (local.get $e)))
      (local.set $y (i32.load offset=8 (local.get $e)))
      (local.set $z (i32.load offset=12 (local.get $e)))
      (local.set $xy (i32.or (local.get $x) (i32.shl (local.get $y) (i32.const 16))))
      (local.set $slot (i32.and (local.get $mask)
        (i32.xor (i32.xor (i32.mul (local.get $x) (i32.const 0x9e3779b1)) (i32.mul (local.get $y) (i32.const 0x85ebca77)))
          (i32.mul (local.get $z) (i32.const 0xc2b2ae3d)))))
      (block $found
        (loop $probe
          (local.set $at (i32.add (local.get $table) (i32.mul (local.get $slot) (i32.const 12))))
          (if (i32.eqz (i32.load offset=4 (local.get $at)))
            (then
              (i32.store (local.get $at) (local.get $xy))
              (i32.store offset=4 (local.get $at) (i32.add (local.get $z) (i32.const 1)))
              (i32.store offset=8 (local.get $at) (local.get $count))
              (local.set $count (i32.add (local.get $count) (i32.const 1)))
              (br $found)))
          (br_if $found (i32.and (i32.eq (i32.load (local.get $at)) (local.get $xy))
            (i32.eq (i32.load offset=4 (local.get $at)) (i32.add (local.get $z) (i32.const 1)))))
          (local.set $slot (i32.and (i32.add (local.get $slot) (i32.const 1)) (local.get $mask)))
          (br $probe)))
      ;; the entry's grid x is no longer needed: it keeps the weld number's address instead
      (local.set $w (i32.add (local.get $welded) (i32.mul (i32.load offset=8 (local.get $at)) (i32.const 24))))
      (i32.store offset=4 (local.get $e) (local.get $w))
      (local.set $s (i32.add (local.get $sums) (i32.mul (i32.load (local.get $e)) (i32.const 12))))
      (f64.store (local.get $w) (f64.add (f64.load (local.get $w)) (f64.promote_f32 (f32.load (local.get $s)))))
      (f64.store offset=8 (local.get $w)
        (f64.add (f64.load offset=8 (local.get $w)) (f64.promote_f32 (f32.load offset=4 (local.get $s)))))
      (f64.store offset=16 (local.get $w)
        (f64.add (f64.load offset=16 (local.get $w)) (f64.promote_f32 (f32.load offset=8 (local.get $s)))))
      (local.set $e (i32.add (local.get $e) (i32.const 16)))
      (br_if $entry (i32.lt_u (local.get $e) (local.get $end))))
    (local.set $e (local.get $open))
    (loop $write
      (local.set $w (i32.load offset=4 (local.get $e)))
      (local.set $s (i32.add (local.get $sums) (i32.mul (i32.load (local.get $e)) (i32.const 12))))
      (f32.store (local.get $s) (f32.demote_f64 (f64.load (local.get $w))))
      (f32.store offset=4 (local.get $s) (f32.demote_f64 (f64.load offset=8 (local.get $w))))
      (f32.store offset=8 (local.get $s) (f32.demote_f64 (f64.load offset=16 (local.get $w))))
      (call $normalise (local.get $s)
        (i32.add (local.get $out) (i32.mul (i32.load (local.get $e)) (i32.const 12))))
      (local.set $e (i32.add (local.get $e) (i32.const 16)))
      (br_if $write (i32.lt_u (local.get $e) (local.get $end))))))
