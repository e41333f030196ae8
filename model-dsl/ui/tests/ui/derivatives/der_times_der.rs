// A product of two derivatives (`der(v) * der(r)`) is reported at the second factor, naming both.

model_dsl::model! {
    pub model Car {
        params { m, I, Cf, vx }
        speed vx;
        states { v, r }

        m * der(v) * der(r) == -Cf * v / vx;
        I * der(r) == -Cf * r / vx;
    }
}

fn main() {}
