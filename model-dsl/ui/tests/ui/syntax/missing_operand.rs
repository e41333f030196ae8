// An equation that ends where an operand is expected is reported at the `;`, and still counts
// as an equation (no follow-on "needs 2 equations").

model_dsl::model! {
    pub model Oscillator {
        params { m, k }
        states { x, v }

        der(x) == v;
        m * der(v) == -k * x + ;
    }
}

fn main() {}
