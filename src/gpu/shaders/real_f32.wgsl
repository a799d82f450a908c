// Single precision.
alias real = f32;

fn exp_real(x: real) -> real {
    return exp(x);
}
