// A function's name used as a value (`sin * x` for `sin(x)`) is reported at the name, saying
// to call it.

model_dsl::model! {
    pub model Pendulum {
        params { g, l }
        states { phi, omega }

        der(phi) == omega;
        l * der(omega) == -g * sin * phi;
    }
}

fn main() {}
