; float × float for the AVR (avr-gcc's __mulsf3), the estimators' most frequent operation: a 9D
; estimator update makes ~285 of them. avr-libc's __mulsf3 (libm's fplib) takes ~120 cycles a
; product, not counting the call: it unpacks both operands through two calls (__fp_split3,
; __fp_splitA), multiplies, then normalises and rounds in general loops and one more call
; (__fp_round). This one takes ~89 on the common path (tests/platform/avr's check measures both): both operands normal numbers (biased exponent 1–254) and the product's exponent
; within 1–253 before normalisation. It unpacks and packs in place, forms the 48-bit product of the
; two 24-bit significands with nine MULs (the three diagonal products moved, not added, into their
; bytes), and rounds to nearest, ties to even, as IEEE 754 does: the same bits as avr-libc (and as
; any IEEE binary32 multiplication), which tests/platform/avr/test_soft_float.py checks over a
; million operand pairs of every class against avr-libc's routine and against the host's float.
; Every other case (a zero, a subnormal, an infinity or a NaN among the operands; a product that
; may overflow or be subnormal) is avr-libc's: the operands are passed on untouched to
; __real___mulsf3.
;
; The program is linked with -Wl,--wrap=__mulsf3 (firmware/platform/avr/Makefile, platformio.ini's
; [avr] link flags): every call of __mulsf3 (the compiler's, and avr-libc's own) comes here, and
; __real___mulsf3 is avr-libc's routine. Wrapping rather than defining __mulsf3 keeps avr-libc's
; object whole (it also holds __mulsf3x, which its sin/exp/atan series call).
;
; avr-gcc's calling convention: a in r25:r22, b in r21:r18 (sign and exponent in the top byte and
; bit 7 of the next), the result in r25:r22; r18–r27, r30, r31 and r0 may be clobbered, r1 is
; zero on return.

    .section .text.__wrap___mulsf3, "ax", @progbits
    .global __wrap___mulsf3
    .type __wrap___mulsf3, @function
__wrap___mulsf3:
    ; The biased exponents Ea (r27) and Eb (r31), from copies: the operands stay as they came.
    movw    r26, r24
    lsl     r26
    rol     r27
    movw    r30, r20
    lsl     r30
    rol     r31
    ; Both normal: E − 1 below 254 unsigned (0 − 1 = 255: a zero or a subnormal; 255 − 1: inf/NaN).
    subi    r27, 1
    cpi     r27, 254
    brsh    .Lgeneral
    subi    r31, 1
    cpi     r31, 254
    brsh    .Lgeneral
    ; The product's exponent, for a product of the significands in [1, 2): E = Ea + Eb − 127; the
    ; common path needs 1 ≤ E ≤ 253 (normalisation may add one, rounding one more: 255, an
    ; infinity, is then the correct result). (Ea − 1) + (Eb − 1) = E + 125, nine bits.
    add     r27, r31
    brcs    .Lhigh
    subi    r27, 126            ; E − 1; a borrow: E < 1
    brcs    .Lgeneral
    rjmp    .Lexponent
.Lgeneral:                      ; within the branches' reach
    jmp     __real___mulsf3
.Lhigh:
    cpi     r27, 123            ; E + 125 − 256 ≤ 122, that is E ≤ 253
    brsh    .Lgeneral
    subi    r27, 126            ; E + 125 − 126, modulo 256
.Lexponent:
    eor     r25, r21
    bst     r25, 7              ; T: the product's sign
    mov     r21, r27            ; E − 1
    ori     r24, 0x80           ; the significands' hidden bits: a = r24:r23:r22, b = r20:r19:r18
    ori     r20, 0x80
    clr     r25                 ; a zero for the carries
    ; P = a × b, 48 bits, p5..p0. The diagonal products a1b1 and a0b0 are moved into bytes 2–3 and
    ; 0–1; then each cross product added, its carry propagated as far as it can reach: up to byte
    ; 5 never (P < 2^48), and none out of byte 3 from the first four products (their sum is at
    ; most 255² (1 + 2·2^8 + 2^16) < 2^32).
    mul     r23, r19            ; a1 b1
    movw    r30, r0             ; p2 = r30, p3 = r31
    mul     r22, r18            ; a0 b0
    movw    r26, r0             ; p0 = r26, p1 = r27
    mul     r22, r19            ; a0 b1
    add     r27, r0
    adc     r30, r1
    adc     r31, r25
    mul     r23, r18            ; a1 b0
    add     r27, r0
    adc     r30, r1
    adc     r31, r25
    or      r26, r27            ; p0, p1 are final: only whether they are zero matters (sticky)
    mul     r24, r18            ; a2 b0
    clr     r27                 ; p4 = r27
    add     r30, r0
    adc     r31, r1
    adc     r27, r25
    mul     r22, r20            ; a0 b2
    add     r30, r0
    adc     r31, r1
    adc     r27, r25
    mul     r23, r20            ; a1 b2 (b0 no longer needed: r18 becomes p5)
    clr     r18
    add     r31, r0
    adc     r27, r1
    adc     r18, r25
    mul     r24, r19            ; a2 b1
    add     r31, r0
    adc     r27, r1
    adc     r18, r25
    mul     r24, r20            ; a2 b2
    add     r27, r0
    adc     r18, r1
    ; P in [2^46, 2^48): the significand is P's top 24 bits (r18:r27:r31) once its bit 47 is set;
    ; below it the round bit (r30's bit 7), below that the sticky bits (the rest of r30, r26).
    sbrs    r18, 7
    rjmp    .Lshift
    inc     r21                 ; the product in [2, 4): its exponent one higher
    rjmp    .Lround
.Lshift:
    lsl     r30
    rol     r31
    rol     r27
    rol     r18
.Lround:
    lsl     r30                 ; C: the round bit; r30: the sticky bits left in its byte
    brcc    .Lpack
    or      r30, r26
    brne    .Lup                ; above half an ulp: up
    sbrs    r31, 0              ; exactly half: to even
    rjmp    .Lpack
.Lup:
    subi    r31, 0xff           ; + 1 (a carry clear after the last byte: 0xffffff overflowed)
    sbci    r27, 0xff
    sbci    r18, 0xff
    brcs    .Lpack
    inc     r21                 ; 1.11…1 + ulp = 2: the exponent one higher, the significand's
                                ; fraction zero (r18 = 0 loses the same hidden bit as 0x80)
.Lpack:
    inc     r21                 ; the biased exponent: E − 1 + 1 (+ 1 for [2, 4), + 1 for the carry)
    lsl     r18                 ; the hidden bit out
    lsr     r21                 ; the exponent's bit 0 into C
    ror     r18                 ; and in as the top bit of the significand's byte
    bld     r21, 7              ; the sign
    mov     r22, r31
    mov     r23, r27
    mov     r24, r18
    mov     r25, r21
    clr     r1
    ret
    .size __wrap___mulsf3, . - __wrap___mulsf3
