// A missing `;` after an equation is reported at the equation's last token, and the next
// equation is still read (no follow-on "needs 2 equations").

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v
        m * der(v) == -k * x;
    }
}

fn main() {}
