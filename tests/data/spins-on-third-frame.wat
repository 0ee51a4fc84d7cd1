;; A feature plugin (the guest ABI of plugins/guest) that works for two frames, then spins
;; forever: the agent must stop it at the frame deadline and go back to the plugin before it.
(module
  ;; 8 pages: room for a 320x240 RGB frame at 4096 and its feature image.
  (memory (export "memory") 8)
  (global $calls (mut i32) (i32.const 0))
  (data (i32.const 16) "spinner")
  (func (export "ww_abi_version") (result i32) (i32.const 1))
  (func (export "ww_name_ptr") (result i32) (i32.const 16))
  (func (export "ww_name_len") (result i32) (i32.const 7))
  (func (export "ww_params_ptr") (result i32) (i32.const 0))
  (func (export "ww_params_len") (result i32) (i32.const 0))
  (func (export "ww_alloc_params") (param i32) (result i32) (i32.const 1024))
  (func (export "ww_init") (param i32 i32 i32 i32) (result i32) (i32.const 0))
  (func (export "ww_error_ptr") (result i32) (i32.const 0))
  (func (export "ww_error_len") (result i32) (i32.const 0))
  (func (export "ww_error_key_ptr") (result i32) (i32.const 0))
  (func (export "ww_error_key_len") (result i32) (i32.const 0))
  (func (export "ww_alloc_input") (param i32) (result i32) (i32.const 4096))
  (func (export "ww_process") (result i32)
    (global.set $calls (i32.add (global.get $calls) (i32.const 1)))
    (if (i32.ge_u (global.get $calls) (i32.const 3)) (then (loop $spin (br $spin))))
    ;; The feature image: whatever lies at 8192 (the frame's bytes), a valid image.
    (i32.const 8192))
)
