; float + float and float − float for the AVR (avr-gcc's __addsf3, __subsf3), the estimators'
; second most frequent operations: a 9D estimator update makes ~210 of them. avr-libc's take
; ~120 cycles each, not counting the call (two calls to unpack, general alignment and normalisation
; loops, one more call to round); these take ~97 on random pairs of the common path, fewer when the
; exponents are close (the alignment's bit loop): both operands normal, biased exponents 25–253.
; Then the sum is normal too (or an exact zero, or an infinity on overflow): a difference that
; cancels leaves at least the smaller operand's last bit, 2^(25 − 150) > 2^-126. Every other case
; is avr-libc's: the operands are passed on untouched to __real___addsf3 (b's sign turned first for
; a difference, as avr-libc's own __subsf3 does).
;
; The sum is rounded to nearest, ties to even, as IEEE 754 says: the same bits as avr-libc (and as
; any IEEE binary32 addition), which tests/platform/avr/test_soft_float.py checks against
; avr-libc's routines and the host's float. The smaller operand b is aligned to the larger a in 32
; bits, its 24-bit significand and a guard byte below a's last bit; whatever falls below the guard
; byte is ORed into its lowest bit (the "sticky" bit). Rounding needs no more: after the sum (at
; most one place of normalisation either way when the operands' exponents differ by 2 or more)
; the round bit is the guard byte's top bit, and a non-zero rest below it decides a tie; a
; subtraction's borrow from the sticky bit stays below the round position, so exact, above and
; below half are told apart as in the exact difference. With exponents 0 or 1 apart nothing falls
; below the guard byte and the difference is exact before rounding.
; The exponents' unpacking and the round-and-pack tail are written as in soft_float_multiply.S, not
; shared with it: the product is formed where its operands are not (its significand ends in
; r18:r27:r31), so a common tail would cost each product moves into these registers and a jump,
; and the Uno links the multiplication alone.
;
; Linked with -Wl,--wrap=__addsf3 -Wl,--wrap=__subsf3 (as soft_float_multiply.S: every call
; comes here, avr-libc's routine is __real___addsf3, its object kept whole for its other users).
; avr-gcc's calling convention: a in r25:r22, b in r21:r18, the result in r25:r22; r18–r27, r30,
; r31 and r0 may be clobbered, r1 is zero on entry and on return.

    .section .text.__wrap___addsf3, "ax", @progbits
    .global __wrap___subsf3
    .type __wrap___subsf3, @function
    .global __wrap___addsf3
    .type __wrap___addsf3, @function
__wrap___subsf3:
    subi    r21, 0x80           ; a − b = a + (−b)
__wrap___addsf3:
    ; The biased exponents Ea (r27) and Eb (r31), from copies: the operands stay as they came.
    movw    r26, r24
    lsl     r26
    rol     r27
    movw    r30, r20
    lsl     r30
    rol     r31
    cpi     r27, 25
    brlo    .Lgeneral
    cpi     r27, 254
    brsh    .Lgeneral
    cpi     r31, 25
    brlo    .Lgeneral
    cpi     r31, 254
    brsh    .Lgeneral
    ; a the operand of the larger exponent (swapped through r1:r0, r1 cleared after), d ≥ 0.
    mov     r26, r27
    sub     r26, r31            ; d = Ea − Eb
    brcc    .Lordered
    movw    r0, r22
    movw    r22, r18
    movw    r18, r0
    movw    r0, r24
    movw    r24, r20
    movw    r20, r0
    clr     r1
    mov     r27, r31            ; the larger exponent
    neg     r26
.Lordered:
    mov     r30, r25
    eor     r30, r21            ; bit 7: the signs differ, a difference of magnitudes
    ori     r24, 0x80           ; the hidden bits: a = r24:r23:r22, b = r20:r19:r18 (its guard r21)
    ori     r20, 0x80
    ; b shifted right by d: whole bytes, then bits; what falls below the guard byte into r31
    ; (bytes) and r0 (bits), the sticky.
    clr     r21
    clr     r31
    clr     r0
    cpi     r26, 32
    brsh    .Lfar
    rjmp    .Lbytes
.Lgeneral:                      ; within the branches' reach
    jmp     __real___addsf3
.Lbyte:
    or      r31, r21
    mov     r21, r18
    mov     r18, r19
    mov     r19, r20
    clr     r20
    subi    r26, 8
.Lbytes:
    cpi     r26, 8
    brsh    .Lbyte
    tst     r26
    breq    .Laligned
.Lbit:
    lsr     r20
    ror     r19
    ror     r18
    ror     r21
    ror     r0
    dec     r26
    brne    .Lbit
.Laligned:
    or      r31, r0
    breq    .Lsum
    ori     r21, 1              ; sticky
.Lsum:
    sbrc    r30, 7
    rjmp    .Ldifference
    add     r22, r18            ; a + b; a's guard byte is zero: the sum's is b's
    adc     r23, r19
    adc     r24, r20
    brcc    .Lround
    ror     r24                 ; in [2, 4): one place right, the carry as the top bit
    ror     r23
    ror     r22
    ror     r21
    brcc    1f
    ori     r21, 1              ; the bit that fell out: sticky
1:  inc     r27
    rjmp    .Lround
.Lfar:                          ; d ≥ 32: all of b below the guard byte
    clr     r18
    clr     r19
    clr     r20
    ldi     r21, 1
    rjmp    .Lsum
.Ldifference:
    neg     r21                 ; a − b, a's guard byte zero: a borrow when b's is not
    sbc     r22, r18
    sbc     r23, r19
    sbc     r24, r20
    brcc    .Lnormalise
    ; b > a, only with d = 0 (then the guard byte is zero): −(a − b), of b's sign
    com     r24
    com     r23
    neg     r22
    sbci    r23, 0xff
    sbci    r24, 0xff
    subi    r25, 0x80
.Lnormalise:                    ; left until the hidden bit is back at r24's bit 7
    tst     r24
    brne    .Lnormalisebits
    mov     r0, r23             ; a whole byte cancelled (d ≤ 1: exact); nothing left: zero
    or      r0, r22
    or      r0, r21
    breq    .Lzero
    mov     r24, r23
    mov     r23, r22
    mov     r22, r21
    clr     r21
    subi    r27, 8
    rjmp    .Lnormalise
.Lshift:
    lsl     r21
    rol     r22
    rol     r23
    rol     r24
    dec     r27
.Lnormalisebits:
    sbrs    r24, 7
    rjmp    .Lshift
.Lround:                        ; r21: the round bit (7) and the sticky bits below it
    cpi     r21, 0x80
    brlo    .Lpack
    brne    .Lup
    sbrs    r22, 0              ; exactly half: to even
    rjmp    .Lpack
.Lup:
    subi    r22, 0xff           ; + 1 (a carry clear after the last byte: 0xffffff overflowed)
    sbci    r23, 0xff
    sbci    r24, 0xff
    brcs    .Lpack
    inc     r27                 ; 1.11…1 + ulp = 2: the exponent one higher, the fraction zero
.Lpack:
    lsl     r24                 ; the hidden bit out
    lsr     r27                 ; the exponent's bit 0 into C
    ror     r24                 ; and in as the top bit of the significand's byte
    andi    r25, 0x80           ; the sign
    or      r25, r27
    ret
.Lzero:                         ; x − x = +0 when rounding to nearest
    clr     r22
    clr     r23
    clr     r24
    clr     r25
    ret
    .size __wrap___addsf3, . - __wrap___subsf3
