// A derivative in an `if` condition (a switch on the acceleration) is reported at the
// condition.

model_dsl::model! {
    pub model Oscillator {
        params { m, k, d }
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x - if der(v) > 0 { d } else { 0 };
    }
}

fn main() {}
