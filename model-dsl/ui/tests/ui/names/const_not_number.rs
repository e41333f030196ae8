// A `const` whose value involves a parameter is reported at the `const`'s name, saying to use
// `let`.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        const g = 9.81 * m;
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x - g;
    }
}

fn main() {}
