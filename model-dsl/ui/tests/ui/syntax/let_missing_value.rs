// A `let` whose value does not parse is reported once, at the `;`: its uses give no follow-on
// "not defined" error.

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        let force = -k * ;

        der(x) == v;
        m * der(v) == force;
    }
}

fn main() {}
