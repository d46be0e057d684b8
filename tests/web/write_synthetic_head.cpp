// Writes the synthetic animatable face model (afm::make_synthetic_face_model: both target directions,
// eye rigs, visemes and expressions) to the .afm.glb named on the command line, for the browser tests.
#include "afm/gltf_io.hpp"
#include "afm/synthetic.hpp"

#include <exception>
#include <iostream>

int main(int argc, char** argv)
{
    if (argc != 2)
    {
        std::cerr << "usage: " << argv[0] << " OUT.afm.glb\n";
        return 2;
    }
    try
    {
        facedrive::afm::write_face_model_glb(argv[1], facedrive::afm::make_synthetic_face_model());
    }
    catch (const std::exception& e)
    {
        std::cerr << e.what() << "\n";
        return 1;
    }
    return 0;
}
