// A parameter named `_` (issue 9 item 4), which Rust cannot take as a field, is rejected on its
// token by the reserved-prefix rule, as is `_m` (the old name of the emitted matrix).

model_dsl::model! {
    pub model Oscillator {
        params { _, _m, k }
        states { x, v }

        der(x) == v;
        der(v) == -k * x;
    }
}

fn main() {}
