;; The depth sort's hot loops (src/loader/wasm-depth-sort.ts drives them; it owns the memory layout).
;;
;; Centres are three planes x[], y[], z[] of nPad floats each (nPad a multiple of 4), relative to the scene's box
;; centre, so a depth is a sum of terms the size of the scene rather than of the camera distance. Padding lanes are
;; NaN: NaN fails every comparison, so they are culled like splats behind the near plane.
;;
;; A key is `top − q`, q the depth quantised over [dMin, dMax] and clamped to [0, top]: far splats get small keys,
;; so ascending keys are back to front. Culled splats get `culled` (= top + 1), the largest key, and land in a tail
;; the caller cuts off. Stable LSD passes keep equal keys in index order.
(module
  (memory (export "memory") 1)

  ;; One pass over the centres: keys[i] and the histograms of both digits. Returns the number of visible splats.
  ;; `hi` = 0 skips the high digit (one-pass sorts). The high digit repeats between neighbours (the loader leaves
  ;; centres in Morton order, so neighbours have similar depths): lanes 0/2 and 1/3 count into two copies of its
  ;; histogram, `hiCopy` bytes apart, so successive increments of one counter do not wait on each other.
  (func (export "keys")
    (param $xs i32) (param $nPad i32) (param $keys i32) (param $lo i32) (param $hi i32) (param $hiCopy i32)
    (param $a f32) (param $b f32) (param $c f32)
    (param $nearRel f32) (param $dMinRel f32) (param $scale f32) (param $top i32) (param $loBits i32)
    (result i32)
    (local $i i32) (local $p i32) (local $ys i32) (local $zs i32) (local $loMask i32) (local $hi2 i32)
    (local $d v128) (local $k v128) (local $vis v128) (local $visible v128)
    (local $va v128) (local $vb v128) (local $vc v128) (local $vnear v128) (local $vmin v128) (local $vscale v128)
    (local $vtop v128) (local $vculled v128)
    (local.set $ys (i32.add (local.get $xs) (i32.shl (local.get $nPad) (i32.const 2))))
    (local.set $zs (i32.add (local.get $ys) (i32.shl (local.get $nPad) (i32.const 2))))
    (local.set $va (f32x4.splat (local.get $a)))
    (local.set $vb (f32x4.splat (local.get $b)))
    (local.set $vc (f32x4.splat (local.get $c)))
    (local.set $vnear (f32x4.splat (local.get $nearRel)))
    (local.set $vmin (f32x4.splat (local.get $dMinRel)))
    (local.set $vscale (f32x4.splat (local.get $scale)))
    (local.set $vtop (i32x4.splat (local.get $top)))
    (local.set $vculled (i32x4.splat (i32.add (local.get $top) (i32.const 1))))
    (local.set $loMask (i32.sub (i32.shl (i32.const 1) (local.get $loBits)) (i32.const 1)))
    (local.set $hi2 (select (i32.add (local.get $hi) (local.get $hiCopy)) (i32.const 0) (local.get $hi)))
    (block $done
      (loop $next
        (br_if $done (i32.ge_u (local.get $i) (local.get $nPad)))
        (local.set $p (i32.shl (local.get $i) (i32.const 2)))
        (local.set $d (f32x4.add (f32x4.add
          (f32x4.mul (local.get $va) (v128.load (i32.add (local.get $xs) (local.get $p))))
          (f32x4.mul (local.get $vb) (v128.load (i32.add (local.get $ys) (local.get $p)))))
          (f32x4.mul (local.get $vc) (v128.load (i32.add (local.get $zs) (local.get $p))))))
        ;; In front of the near plane and finite (an infinite depth has no place in the order).
        (local.set $vis (v128.and
          (f32x4.gt (local.get $d) (local.get $vnear))
          (f32x4.lt (local.get $d) (v128.const f32x4 inf inf inf inf))))
        ;; Saturating conversion, then an integer clamp: no float min/max (NaN rules make those slow in wasm).
        (local.set $k (i32x4.trunc_sat_f32x4_s
          (f32x4.mul (f32x4.sub (local.get $d) (local.get $vmin)) (local.get $vscale))))
        (local.set $k (i32x4.min_s (i32x4.max_s (local.get $k) (v128.const i32x4 0 0 0 0)) (local.get $vtop)))
        (local.set $k (v128.bitselect
          (i32x4.sub (local.get $vtop) (local.get $k)) (local.get $vculled) (local.get $vis)))
        (local.set $visible (i32x4.sub (local.get $visible) (local.get $vis)))
        (v128.store (i32.add (local.get $keys) (local.get $p)) (local.get $k))
        (call $count (local.get $lo) (local.get $hi) (i32x4.extract_lane 0 (local.get $k)) (local.get $loMask) (local.get $loBits))
        (call $count (local.get $lo) (local.get $hi2) (i32x4.extract_lane 1 (local.get $k)) (local.get $loMask) (local.get $loBits))
        (call $count (local.get $lo) (local.get $hi) (i32x4.extract_lane 2 (local.get $k)) (local.get $loMask) (local.get $loBits))
        (call $count (local.get $lo) (local.get $hi2) (i32x4.extract_lane 3 (local.get $k)) (local.get $loMask) (local.get $loBits))
        (local.set $i (i32.add (local.get $i) (i32.const 4)))
        (br $next)))
    (i32.add
      (i32.add (i32x4.extract_lane 0 (local.get $visible)) (i32x4.extract_lane 1 (local.get $visible)))
      (i32.add (i32x4.extract_lane 2 (local.get $visible)) (i32x4.extract_lane 3 (local.get $visible)))))

  (func $count (param $lo i32) (param $hi i32) (param $k i32) (param $loMask i32) (param $loBits i32)
    (local $at i32)
    (local.set $at (i32.add (local.get $lo) (i32.shl (i32.and (local.get $k) (local.get $loMask)) (i32.const 2))))
    (i32.store (local.get $at) (i32.add (i32.load (local.get $at)) (i32.const 1)))
    (if (local.get $hi)
      (then
        (local.set $at (i32.add (local.get $hi) (i32.shl (i32.shr_u (local.get $k) (local.get $loBits)) (i32.const 2))))
        (i32.store (local.get $at) (i32.add (i32.load (local.get $at)) (i32.const 1))))))

  ;; One-pass sort: out[offsets[key]++] = i, for keys of at most 16 bits (offsets: the exclusive prefix sums).
  (func (export "scatterByKey") (param $keys i32) (param $n i32) (param $offsets i32) (param $out i32)
    (local $i i32) (local $at i32) (local $dst i32)
    (block $done
      (loop $next
        (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
        (local.set $at (i32.add (local.get $offsets) (i32.shl (i32.load (local.get $keys)) (i32.const 2))))
        (local.set $dst (i32.load (local.get $at)))
        (i32.store (local.get $at) (i32.add (local.get $dst) (i32.const 1)))
        (i32.store (i32.add (local.get $out) (i32.shl (local.get $dst) (i32.const 2))) (local.get $i))
        (local.set $keys (i32.add (local.get $keys) (i32.const 4)))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $next))))

  ;; First of two passes: by the low digit, into words (high digit << idxBits | index), so the second pass reads
  ;; one array. The caller keeps the high digit within 32 − idxBits bits.
  (func (export "scatterLow") (param $keys i32) (param $n i32) (param $offsets i32) (param $words i32) (param $loBits i32) (param $idxBits i32)
    (local $i i32) (local $k i32) (local $at i32) (local $dst i32) (local $loMask i32)
    (local.set $loMask (i32.sub (i32.shl (i32.const 1) (local.get $loBits)) (i32.const 1)))
    (block $done
      (loop $next
        (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
        (local.set $k (i32.load (local.get $keys)))
        (local.set $at (i32.add (local.get $offsets) (i32.shl (i32.and (local.get $k) (local.get $loMask)) (i32.const 2))))
        (local.set $dst (i32.load (local.get $at)))
        (i32.store (local.get $at) (i32.add (local.get $dst) (i32.const 1)))
        (i32.store (i32.add (local.get $words) (i32.shl (local.get $dst) (i32.const 2)))
          (i32.or (i32.shl (i32.shr_u (local.get $k) (local.get $loBits)) (local.get $idxBits)) (local.get $i)))
        (local.set $keys (i32.add (local.get $keys) (i32.const 4)))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $next))))

  ;; Second pass: by the high digit, writing the indices.
  (func (export "scatterHigh") (param $words i32) (param $n i32) (param $offsets i32) (param $out i32) (param $idxBits i32)
    (local $i i32) (local $w i32) (local $at i32) (local $dst i32) (local $idxMask i32)
    (local.set $idxMask (i32.sub (i32.shl (i32.const 1) (local.get $idxBits)) (i32.const 1)))
    (block $done
      (loop $next
        (br_if $done (i32.ge_u (local.get $i) (local.get $n)))
        (local.set $w (i32.load (local.get $words)))
        (local.set $at (i32.add (local.get $offsets) (i32.shl (i32.shr_u (local.get $w) (local.get $idxBits)) (i32.const 2))))
        (local.set $dst (i32.load (local.get $at)))
        (i32.store (local.get $at) (i32.add (local.get $dst) (i32.const 1)))
        (i32.store (i32.add (local.get $out) (i32.shl (local.get $dst) (i32.const 2)))
          (i32.and (local.get $w) (local.get $idxMask)))
        (local.set $words (i32.add (local.get $words) (i32.const 4)))
        (local.set $i (i32.add (local.get $i) (i32.const 1)))
        (br $next))))
)
