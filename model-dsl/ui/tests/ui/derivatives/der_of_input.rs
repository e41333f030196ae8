// `der()` of an input (its derivative is not known) is reported at the argument.

model_dsl::model! {
    pub model Steered {
        params { m, Cf, vx, is }
        speed vx;
        states { vy }
        inputs { delta_H }

        m * der(vy) == Cf * (delta_H / is - vy / vx) + der(delta_H);
    }
}

fn main() {}
